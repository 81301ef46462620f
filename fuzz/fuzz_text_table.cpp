// The text reader: the format's inspection, then every column and a recording with the
// time and the sensors found. Any outcome but an error value or a result is a finding, and
// so is a value the reader's fast paths (a line indexed whole, fields skipped over) give
// otherwise than its careful path: each data line split and parsed field by field.
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string_view>
#include <vector>

#include "input_file.hpp"
#include "io/line_fields.hpp"
#include "triax/io/recording.hpp"
#include "triax/io/text_table.hpp"

namespace {

// The table's values against each data line parsed by the careful path; aborts on a difference.
void check_against_careful_path(const std::uint8_t* data, std::size_t size, const triax::io::TextFormat& format,
                                const triax::io::Table& table) {
  using namespace triax::io::detail;
  std::string_view text(reinterpret_cast<const char*>(data), size);
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::size_t skip = format.has_header ? format.header_line : format.skip_lines;
  std::vector<Field> fields;
  std::size_t row = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    const std::string_view line = text.substr(0, nl);
    text.remove_prefix(nl == std::string_view::npos ? text.size() : nl + 1);
    if (skip > 0) {
      --skip;
      continue;
    }
    if (classify(line) != LineKind::data) continue;
    if (split_fields(line, format.delimiter, fields) || fields.size() != format.names.size()) std::abort();
    if (row >= table.rows) std::abort();
    for (std::size_t k = 0; k < table.columns.size(); ++k) {
      const Field f = fields[static_cast<std::size_t>(table.columns[k])];
      double expected = 0;
      if (parse_number(line.data() + f.begin, line.data() + f.end, expected) != NumberStatus::ok) std::abort();
      const double got = table.values[k][row];
      if (std::memcmp(&got, &expected, sizeof got) != 0) std::abort();
    }
    ++row;
  }
  if (row != table.rows) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = triax::fuzz::write_input(data, size, ".csv");
  auto format = triax::io::inspect_text(path);
  if (!format) return 0;
  triax::io::ReadOptions options;
  for (std::size_t c = 0; c < format->names.size() && c < 64; ++c) options.columns.push_back(static_cast<int>(c));
  options.threads = 1;
  if (auto table = triax::io::read_text_table(*format, options)) {
    for (const auto& column : table->values) {
      for (double v : column) {
        if (!std::isfinite(v)) std::abort();  // the reader promises finite numbers
      }
    }
    check_against_careful_path(data, size, *format, *table);
  }
  triax::io::LoadOptions load;
  load.rate_hz = 100;
  load.threads = 1;
  if (auto rec = triax::io::load_recording(path, load)) {
    for (std::size_t i = 0; i + 1 < rec->t_ns.size(); ++i) {
      if (!(rec->t_ns[i + 1] > rec->t_ns[i])) std::abort();  // strictly increasing, no overflow
    }
    if (rec->size() > 0) (void)rec->time_s(rec->size() - 1);
  }
  return 0;
}
