#include "triax/io/recording_merge.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <utility>
#include <vector>

namespace triax::io {
namespace {

// For each of `times`, the sample j of `r` before it and the weight w of the one after:
// value = (1 - w) x_j + w x_j+1.
std::vector<std::pair<std::size_t, double>> interpolation(const std::vector<std::int64_t>& times, const Recording& r) {
  std::vector<std::pair<std::size_t, double>> out;
  out.reserve(times.size());
  std::size_t j = 0;
  for (const std::int64_t t : times) {
    while (j + 2 < r.t_ns.size() && r.t_ns[j + 1] < t) ++j;
    const double span = static_cast<double>(r.t_ns[j + 1] - r.t_ns[j]);
    out.emplace_back(j, std::clamp(static_cast<double>(t - r.t_ns[j]) / span, 0.0, 1.0));
  }
  return out;
}

}  // namespace

Expected<Recording> merge_by_time(const Recording& base, const std::vector<Recording>& others) {
  if (base.t_ns.empty()) return Error{fmt::format("{}: merging by time needs a time column", base.path)};
  std::int64_t from = base.t_ns.front(), to = base.t_ns.back();
  for (const Recording& r : others) {
    if (r.t_ns.size() < 2) return Error{fmt::format("{}: merging by time needs a time column", r.path)};
    from = std::max(from, r.t_ns.front());
    to = std::min(to, r.t_ns.back());
  }
  if (to <= from) {
    return Error{fmt::format("{} and the other files share no time: their timestamps do not overlap", base.path)};
  }
  const auto first =
      static_cast<std::size_t>(std::lower_bound(base.t_ns.begin(), base.t_ns.end(), from) - base.t_ns.begin());
  const auto last =
      static_cast<std::size_t>(std::upper_bound(base.t_ns.begin(), base.t_ns.end(), to) - base.t_ns.begin());
  const auto n = static_cast<Eigen::Index>(last - first);
  Recording out;
  out.path = base.path;
  out.rate_hz = base.rate_hz;
  out.t_ns.assign(base.t_ns.begin() + static_cast<std::ptrdiff_t>(first),
                  base.t_ns.begin() + static_cast<std::ptrdiff_t>(last));
  for (Sensor s : kAllSensors) {
    if (base.has(s)) out.sensors[s] = base[s].middleCols(static_cast<Eigen::Index>(first), n);
  }
  // The temperature: the base's own, else the first other file's, interpolated like its sensors.
  const bool own_temperature = !base.temperature.empty() && base.temperature.size() == base.t_ns.size();
  if (own_temperature) {
    out.temperature.assign(base.temperature.begin() + static_cast<std::ptrdiff_t>(first),
                           base.temperature.begin() + static_cast<std::ptrdiff_t>(last));
  }
  for (const Recording& r : others) {
    const auto at = interpolation(out.t_ns, r);
    if (out.temperature.empty() && r.temperature.size() == r.t_ns.size()) {
      out.temperature.resize(static_cast<std::size_t>(n));
      for (std::size_t i = 0; i < at.size(); ++i) {
        const auto [j, w] = at[i];
        out.temperature[i] = (1 - w) * r.temperature[j] + w * r.temperature[j + 1];
      }
    }
    for (Sensor s : kAllSensors) {
      if (!r.has(s)) continue;
      if (out.has(s)) return Error{fmt::format("{}: the {} is in more than one file", r.path, to_string(s))};
      Eigen::Matrix3Xd x(3, n);
      for (Eigen::Index i = 0; i < n; ++i) {
        const auto [j, w] = at[static_cast<std::size_t>(i)];
        x.col(i) = (1 - w) * r[s].col(static_cast<Eigen::Index>(j)) + w * r[s].col(static_cast<Eigen::Index>(j + 1));
      }
      out.sensors[s] = std::move(x);
    }
  }
  return out;
}

Expected<Recording> merge_imu(const Recording& accelerometer, const Recording& gyroscope) {
  auto merged = merge_by_time(gyroscope, {accelerometer});
  // Messages about the pair name both files.
  if (merged) merged->path = accelerometer.path + " + " + gyroscope.path;
  return merged;
}

}  // namespace triax::io
