#include "triax/io/text_rows.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "line_fields.hpp"

namespace triax::io {
namespace {

std::string_view without_bom(std::string_view line) {
  return line.substr(0, 3) == "\xEF\xBB\xBF" ? line.substr(3) : line;
}

std::string_view without_cr(std::string_view line) {
  return !line.empty() && line.back() == '\r' ? line.substr(0, line.size() - 1) : line;
}

std::string binary_data(std::string_view line, std::uint32_t at) {
  return fmt::format("found binary data (byte 0x{:02x}) at character {}, expected text",
                     static_cast<unsigned char>(line[at]), at + 1);
}

}  // namespace

Expected<std::optional<Delimiter>> delimiter_from_format(std::string_view format) {
  if (format == "auto") return std::optional<Delimiter>{};
  if (format == "csv") return std::optional<Delimiter>{Delimiter::comma};
  if (format == "semicolon") return std::optional<Delimiter>{Delimiter::semicolon};
  if (format == "tsv") return std::optional<Delimiter>{Delimiter::tab};
  if (format == "whitespace") return std::optional<Delimiter>{Delimiter::whitespace};
  return Error{fmt::format("{}: expected auto, csv, semicolon, tsv or whitespace", format)};
}

Status TextRowOptions::validate() const {
  if (!(time_limit >= 0) || !std::isfinite(time_limit)) {
    return Error{fmt::format("time limit {}: expected a finite value >= 0 (0: none)", time_limit)};
  }
  for (std::size_t k = 0; k < also.size(); ++k) {
    if (also[k] == sensor || std::find(also.begin(), also.begin() + static_cast<std::ptrdiff_t>(k), also[k]) !=
                                 also.begin() + static_cast<std::ptrdiff_t>(k)) {
      return Error{fmt::format("the {} is asked for twice", to_string(also[k]))};
    }
  }
  return Ok{};
}

TextRowReader::TextRowReader(TextRowOptions options) : options_(std::move(options)) {
  format_.path = options_.name;
  sensors_.push_back(options_.sensor);
  sensors_.insert(sensors_.end(), options_.also.begin(), options_.also.end());
  for (auto& v : row_) v.setZero();
}

LineOutcome TextRowReader::pass_over(const Error& reason) {
  ++passed_over_;
  reason_ = reason.prefixed(fmt::format("line {}: ", lines_));
  return LineOutcome::passed_over;
}

LineOutcome TextRowReader::feed(std::string_view line) {
  ++lines_;
  line = without_cr(without_bom(line));
  if (detail::classify(line) != detail::LineKind::data) {
    reason_ = Error{};
    return LineOutcome::passed_over;
  }
  return has_format() ? take_row(line) : learn(line);
}

// A line that names the sensor's columns fixes the format; any other (a banner, a
// logger's key,value preamble) is passed over.
LineOutcome TextRowReader::learn(std::string_view line) {
  std::vector<detail::Field> fields;
  TextFormat format = format_;
  format.delimiter = options_.delimiter ? *options_.delimiter : detail::detect_delimiter(line);
  if (auto bad = detail::split_fields(line, format.delimiter, fields)) {
    return pass_over(binary_data(line, *bad));
  }
  std::vector<bool> number(fields.size());
  for (std::size_t c = 0; c < fields.size(); ++c) {
    double value = 0.0;
    number[c] = detail::parse_number(line.data() + fields[c].begin, line.data() + fields[c].end, value) ==
                detail::NumberStatus::ok;
  }
  const bool all_numbers = std::find(number.begin(), number.end(), false) == number.end();
  if (fields.size() == 2 && !number[0] && number[1]) return pass_over("a key,value line (a logger's preamble)");
  format.has_header = !all_numbers;
  format.header_line = all_numbers ? 0 : lines_;
  format.names = all_numbers ? detail::generated_names(fields.size()) : detail::header_names(line, fields);
  if (all_numbers && rejected_ && rejected_->fields == fields.size() && rejected_->delimiter == format.delimiter) {
    return pass_over(rejected_->reason.prefixed(fmt::format("a row under the header of line {}: ", rejected_->line)));
  }
  auto map = resolve_columns(format, options_.columns, options_.sensor);
  const auto absent =
      !map ? sensors_.end()
           : std::find_if(sensors_.begin(), sensors_.end(), [&](Sensor s) { return !(*map)[s].has_value(); });
  if (!map || absent != sensors_.end()) {
    Error reason = map ? missing_columns(format, *absent) : map.error();
    if (!all_numbers) rejected_ = RejectedHeader{lines_, fields.size(), format.delimiter, reason};
    return pass_over(std::move(reason));
  }
  format_ = std::move(format);
  if (options_.time && map->time) time_column_ = *map->time;
  columns_.emplace();
  if (time_column_ >= 0) columns_->push_back(time_column_);
  for (Sensor s : sensors_) columns_->insert(columns_->end(), (*map)[s]->begin(), (*map)[s]->end());
  if (format_.has_header) {
    header_ = line;
    return LineOutcome::format;
  }
  return take_row(line);
}

std::vector<std::string> TextRowReader::field_names() const {
  std::vector<std::string> names;
  if (time_column_ >= 0) names.emplace_back("t");
  for (Sensor s : sensors_) {
    const char p = column_prefix(s);
    for (const char axis : {'x', 'y', 'z'}) names.push_back(std::string{p, axis});
  }
  return names;
}

LineOutcome TextRowReader::take_row(std::string_view line) {
  if (format_.has_header && line == header_) return pass_over("the header again (the device restarted?)");
  std::vector<detail::Field> fields;
  if (auto bad = detail::split_fields(line, format_.delimiter, fields)) {
    return pass_over(binary_data(line, *bad));
  }
  if (fields.size() != format_.names.size()) {
    return pass_over(fmt::format("found {} field{}, expected {}", fields.size(), fields.size() == 1 ? "" : "s",
                                 format_.names.size()));
  }
  row_fields_.clear();
  std::array<double, 1 + 3 * 3> values{};  // the time, then up to three sensors' x, y, z
  for (std::size_t k = 0; k < columns_->size(); ++k) {
    const auto column = static_cast<std::size_t>((*columns_)[k]);
    const detail::Field& f = fields[column];
    const std::string_view text = line.substr(f.begin, f.end - f.begin);
    const auto status = detail::parse_number(text.data(), text.data() + text.size(), values[k]);
    if (status != detail::NumberStatus::ok) {
      return pass_over(fmt::format("found {} in column {} ({}), expected a {}number", detail::describe_token(text),
                                   column + 1, format_.names[column],
                                   status == detail::NumberStatus::not_finite ? "finite " : ""));
    }
    row_fields_.push_back(text);
  }
  const std::size_t first = time_column_ >= 0 ? 1 : 0;
  if (time_column_ >= 0) {
    const double t = values[0];
    if (options_.time_limit > 0 && std::abs(t) > options_.time_limit) {
      return pass_over(fmt::format("found time {} in column {}, beyond the clock's range (+-{:g})", row_fields_[0],
                                   time_column_ + 1, options_.time_limit));
    }
    if (last_time_ && !(t > *last_time_)) {
      return pass_over(
          fmt::format("found time {} in column {}, expected one after the last row's ({:.17g}): "
                      "the device restarted?",
                      row_fields_[0], time_column_ + 1, *last_time_));
    }
    last_time_ = t;
    time_ = t;
  }
  for (std::size_t k = 0; k < sensors_.size(); ++k) {
    const std::size_t at = first + 3 * k;
    row_[sensors_[k]] = Eigen::Vector3d(values[at], values[at + 1], values[at + 2]);
  }
  ++rows_;
  reason_ = Error{};
  return LineOutcome::row;
}

}  // namespace triax::io
