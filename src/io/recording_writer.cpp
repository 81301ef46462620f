#include "triax/io/recording_writer.hpp"

#include <fmt/format.h>

#include "triax/io/atomic_file.hpp"

namespace triax::io {
namespace {

// Seconds from integer nanoseconds, exactly (a ROS epoch stamp keeps its nanoseconds), with at
// least 6 decimals.
void write_seconds(fmt::memory_buffer& out, std::int64_t t_ns) {
  const bool negative = t_ns < 0;
  const std::uint64_t magnitude = negative ? 0 - static_cast<std::uint64_t>(t_ns) : static_cast<std::uint64_t>(t_ns);
  std::uint64_t fraction = magnitude % 1000000000u;
  int digits = 9;
  while (digits > 6 && fraction % 10 == 0) {
    fraction /= 10;
    --digits;
  }
  fmt::format_to(std::back_inserter(out), "{}{}.{:0{}}", negative ? "-" : "", magnitude / 1000000000u, fraction,
                 digits);
}

}  // namespace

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
  const bool has_temperature = rec.temperature.size() == rec.size() && rec.size() > 0;
  if (has_temperature) header += header.empty() ? "temp" : ",temp";
  fmt::format_to(std::back_inserter(out), "{}\n", header);
  const std::size_t n = rec.size();
  for (std::size_t i = 0; i < n; ++i) {
    bool first = true;
    if (has_time) {
      write_seconds(out, rec.t_ns[i]);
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
    if (has_temperature) {
      if (!first) out.push_back(',');
      fmt::format_to(std::back_inserter(out), "{}", rec.temperature[i]);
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
