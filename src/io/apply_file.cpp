#include "triax/io/apply_file.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <fstream>

#include "line_fields.hpp"
#include "triax/io/atomic_file.hpp"
#include "triax/io/sensor_correction.hpp"

namespace triax::io {

Expected<ApplyResult> apply_to_file(const CalibrationFile& calibration, const std::string& input,
                                    const std::string& output, const LoadOptions& options) {
  auto format = inspect_text(input, options.skip_lines);
  if (!format) return format.error();
  // A headerless x y z file belongs to the one sensor the calibration holds.
  std::optional<Sensor> primary = options.primary;
  int calibrated = 0;
  for (Sensor s : kAllSensors) {
    if (calibration[s] || calibration.thermal[s]) {
      ++calibrated;
      if (!primary) primary = s;
    }
  }
  if (calibrated != 1 && !options.primary) primary.reset();
  auto map = resolve_columns(*format, options.columns, primary);
  if (!map) return map.error();
  ApplyResult result;
  PerSensor<std::optional<SensorCorrection>> corrections;
  for (Sensor s : kAllSensors) {
    if (!(*map)[s]) continue;
    const SensorCorrection correction(calibration, s);
    if (correction.has_thermal() && !map->temperature) {
      result.warnings.push_back(
          (Message{} << fmt::format("{}: the {}'s thermal calibration is left out: the file has no temperature "
                                    "column (name it temp, or ",
                                    input, to_string(s))
                     << mention("LoadOptions::columns", "temp=N") << ")")
              .error(ErrorCode::bad_input));
      if (!correction.has_static()) continue;
    }
    if (correction.empty()) continue;
    result.applied.push_back(s);
    if (correction.has_thermal() && map->temperature) result.thermal.push_back(s);
    corrections[s] = correction;
  }
  if (result.applied.empty() && !result.warnings.empty()) return result.warnings.front();
  if (result.applied.empty()) {
    return (Message{} << fmt::format("{}: none of the calibrated sensors has columns in this file (columns: {}); "
                                     "name them with ",
                                     input, fmt::join(format->names, ", "))
                      << mention("LoadOptions::columns"))
        .error(ErrorCode::bad_input);
  }
  std::ifstream in(input, std::ios::binary);
  if (!in) return Error{fmt::format("{}: cannot open", input)};
  AtomicFile out(output);
  if (auto s = out.open(); !s) return s.error();

  std::string line, rewritten;
  std::vector<detail::Field> fields;
  fmt::memory_buffer buffer;
  std::uint64_t line_no = 0;
  const std::size_t first_data_line = format->has_header ? format->header_line + 1 : format->skip_lines + 1;
  while (std::getline(in, line)) {
    ++line_no;
    const bool had_newline = !in.eof();
    if (line_no < first_data_line || detail::classify(line) != detail::LineKind::data) {
      buffer.append(line);
      if (had_newline) buffer.push_back('\n');
      continue;
    }
    if (auto bad = detail::split_fields(line, format->delimiter, fields)) {
      return Error{fmt::format("{}:{}:{}: found binary data (byte 0x{:02x}), expected text", input, line_no, *bad + 1,
                               static_cast<unsigned char>(line[*bad]))};
    }
    if (fields.size() != format->names.size()) {
      return Error{fmt::format("{}:{}:{}: found {} fields, expected {}", input, line_no, line.size() + 1, fields.size(),
                               format->names.size())};
    }
    std::optional<double> temperature;
    if (!result.thermal.empty()) {
      const int c = *map->temperature;
      const detail::Field f = fields[static_cast<std::size_t>(c)];
      double value = 0.0;
      const auto status = detail::parse_number(line.data() + f.begin, line.data() + f.end, value);
      if (status != detail::NumberStatus::ok) {
        return Error{fmt::format("{}:{}:{}: found {} in column {} ({}), expected a temperature in deg C", input,
                                 line_no, f.begin + 1,
                                 detail::describe_token(std::string_view(line).substr(f.begin, f.end - f.begin)), c + 1,
                                 format->names[static_cast<std::size_t>(c)])};
      }
      temperature = value;
    }
    // Replacement text per field, applied left to right.
    std::vector<std::pair<std::size_t, std::string>> replace;
    for (Sensor s : result.applied) {
      const auto& cols = *(*map)[s];
      Eigen::Vector3d raw;
      for (int k = 0; k < 3; ++k) {
        const detail::Field f = fields[static_cast<std::size_t>(cols[static_cast<std::size_t>(k)])];
        const auto status = detail::parse_number(line.data() + f.begin, line.data() + f.end, raw[k]);
        if (status != detail::NumberStatus::ok) {
          return Error{fmt::format("{}:{}:{}: found {} in column {} ({}), expected {}", input, line_no, f.begin + 1,
                                   detail::describe_token(std::string_view(line).substr(f.begin, f.end - f.begin)),
                                   cols[static_cast<std::size_t>(k)] + 1,
                                   format->names[static_cast<std::size_t>(cols[static_cast<std::size_t>(k)])],
                                   status == detail::NumberStatus::not_finite ? "a finite number" : "a number")};
        }
      }
      const Eigen::Vector3d value = (*corrections[s])(raw, temperature);
      for (int k = 0; k < 3; ++k) replace.emplace_back(cols[static_cast<std::size_t>(k)], fmt::format("{}", value[k]));
    }
    std::sort(replace.begin(), replace.end());
    std::size_t pos = 0;
    for (const auto& [column, text] : replace) {
      const detail::Field f = fields[column];
      buffer.append(line.data() + pos, line.data() + f.begin);
      buffer.append(text);
      pos = f.end;
    }
    buffer.append(line.data() + pos, line.data() + line.size());
    if (had_newline) buffer.push_back('\n');
    ++result.rows;
    if (buffer.size() > (1u << 20)) {
      if (auto s = out.write({buffer.data(), buffer.size()}); !s) return s.error();
      buffer.clear();
    }
  }
  if (auto s = out.write({buffer.data(), buffer.size()}); !s) return s.error();
  if (auto s = out.commit(); !s) return s.error();
  return result;
}

}  // namespace triax::io
