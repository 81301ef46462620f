#include "triax/io/recording_writer.hpp"

#include <fmt/format.h>

#include "triax/io/atomic_file.hpp"

namespace triax::io {

Status write_recording_csv(const std::string& path, const Recording& rec, int digits) {
  AtomicFile file(path);
  if (auto s = file.open(); !s) return s;
  fmt::memory_buffer out;
  const bool has_time = !rec.t_ns.empty();
  std::string header = has_time ? "t" : "";
  for (Sensor s : kAllSensors) {
    if (!rec.has(s)) continue;
    for (char axis : {'x', 'y', 'z'}) {
      if (!header.empty()) header += ',';
      header += column_prefix(s);
      header += axis;
    }
  }
  fmt::format_to(std::back_inserter(out), "{}\n", header);
  const std::size_t n = rec.size();
  for (std::size_t i = 0; i < n; ++i) {
    bool first = true;
    if (has_time) {
      fmt::format_to(std::back_inserter(out), "{:.6f}", static_cast<double>(rec.t_ns[i]) * 1e-9);
      first = false;
    }
    for (Sensor s : kAllSensors) {
      if (!rec.has(s)) continue;
      const auto col = rec[s].col(static_cast<Eigen::Index>(i));
      for (int k = 0; k < 3; ++k) {
        if (!first) out.push_back(',');
        if (digits > 0) {
          fmt::format_to(std::back_inserter(out), "{:.{}g}", col[k], digits);
        } else {
          fmt::format_to(std::back_inserter(out), "{}", col[k]);
        }
        first = false;
      }
    }
    out.push_back('\n');
    if (out.size() > (1u << 20)) {
      if (auto s = file.write({out.data(), out.size()}); !s) return s;
      out.clear();
    }
  }
  if (auto s = file.write({out.data(), out.size()}); !s) return s;
  return file.commit();
}

}  // namespace triax::io
