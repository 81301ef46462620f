// The text reader: the format's inspection, then every column and a recording with the
// time and the sensors found. Any outcome but an error value or a result is a finding.
#include <cmath>
#include <cstdlib>

#include "input_file.hpp"
#include "triax/io/recording.hpp"
#include "triax/io/text_table.hpp"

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
