#include "triax/static/static_detector.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace triax {
namespace {

// Variance summed over the three axes for every window [i, i + w).
std::vector<double> moving_variance(const Eigen::Matrix3Xd& x, std::size_t w) {
  const auto n = static_cast<std::size_t>(x.cols());
  std::vector<double> out(n - w + 1);
  // Prefix sums of values shifted by the first sample keep raw counts (~32768) exact enough.
  const Eigen::Vector3d shift = x.col(0);
  std::vector<Eigen::Vector3d> s1(n + 1, Eigen::Vector3d::Zero()), s2(n + 1, Eigen::Vector3d::Zero());
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d d = x.col(static_cast<Eigen::Index>(i)) - shift;
    s1[i + 1] = s1[i] + d;
    s2[i + 1] = s2[i] + d.cwiseProduct(d);
  }
  const double inv_w = 1.0 / static_cast<double>(w);
  for (std::size_t i = 0; i + w <= n; ++i) {
    const Eigen::Vector3d m = (s1[i + w] - s1[i]) * inv_w;
    const Eigen::Vector3d v = (s2[i + w] - s2[i]) * inv_w - m.cwiseProduct(m);
    out[i] = std::max(0.0, v.sum()) * static_cast<double>(w) / static_cast<double>(w - 1);
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / 3.14159265358979323846;
}

}  // namespace

Status StaticOptions::validate() const {
  if (!(window_s > 0)) return Error{fmt::format("static window {} s: expected > 0", window_s)};
  if (!(min_static_s > 0))
    return invalid_option("StaticOptions::min_static_s", fmt::format("{}", min_static_s), "> 0", "s");
  if (!(threshold_factor > 1)) return Error{fmt::format("threshold factor {}: expected > 1", threshold_factor)};
  if (!(merge_gap_s >= 0) || !(trim_s >= 0) || !(merge_angle_deg >= 0)) {
    return Error{"merge gap, merge angle and trim must be >= 0"};
  }
  return Ok{};
}

std::vector<Eigen::Vector3d> interval_means(const std::vector<StaticInterval>& intervals, Sensor sensor) {
  std::vector<Eigen::Vector3d> means;
  means.reserve(intervals.size());
  for (const auto& iv : intervals) means.push_back(*iv.mean[sensor]);
  return means;
}

Eigen::Vector3d interval_mean(const Eigen::Matrix3Xd& x, std::size_t begin, std::size_t end) {
  const auto n = static_cast<Eigen::Index>(end - begin);
  const auto part = x.middleCols(static_cast<Eigen::Index>(begin), n);
  const Eigen::Vector3d mean = part.rowwise().mean();
  if (mean.allFinite()) return mean;
  // Finite samples near the largest double overflow their sum: the sum of x / n cannot.
  return (part / static_cast<double>(n)).rowwise().sum();
}

Expected<StaticDetection> detect_static(const io::Recording& rec, const StaticOptions& options) {
  if (auto s = options.validate(); !s) return s.error();
  if (!(rec.rate_hz > 0)) return io::no_sample_rate(rec.path);
  std::vector<Sensor> detectors;
  if (rec.has(Sensor::accelerometer)) detectors.push_back(Sensor::accelerometer);
  if (rec.has(Sensor::gyroscope) && (options.use_gyro || detectors.empty())) detectors.push_back(Sensor::gyroscope);
  if (detectors.empty()) {
    return Error{fmt::format("{}: still intervals are found from the accelerometer or gyroscope; the file has neither",
                             rec.path)};
  }
  const std::size_t n = rec.size();
  StaticDetection det;
  det.window = std::max<std::size_t>(3, static_cast<std::size_t>(std::lround(options.window_s * rec.rate_hz)));
  if (n < det.window + 1) {
    return Error{fmt::format("{}: {} samples is shorter than one {} s window ({} samples at {:.6g} Hz)", rec.path, n,
                             options.window_s, det.window, rec.rate_hz)};
  }
  const std::size_t w = det.window;
  const std::size_t nw = n - w + 1;
  std::vector<char> still_window(nw, 1);
  std::size_t initial_windows = nw;  // windows from the start that are still on every sensor
  std::vector<std::vector<double>> variances;
  for (Sensor s : detectors) {
    variances.push_back(moving_variance(rec[s], w));
    const auto& var = variances.back();
    det.used[s] = true;
    det.noise_variance[s] = quantile(var, 0.10);
    det.threshold[s] = options.threshold_factor * det.noise_variance[s];
    std::size_t init = 0;
    while (init < nw && var[init] < det.threshold[s]) ++init;
    initial_windows = std::min(initial_windows, init);
  }
  const double initial_s = static_cast<double>(initial_windows + w - 1) / rec.rate_hz;
  if (initial_windows > 0 && initial_s >= options.min_init_s) {
    det.initial = std::make_pair<std::size_t, std::size_t>(0, initial_windows + w - 1);
    det.noise_source = "initial still period";
    for (std::size_t d = 0; d < detectors.size(); ++d) {
      const Sensor s = detectors[d];
      std::vector<double> head(variances[d].begin(),
                               variances[d].begin() + static_cast<std::ptrdiff_t>(initial_windows));
      det.noise_variance[s] = quantile(std::move(head), 0.5);
      det.threshold[s] = options.threshold_factor * det.noise_variance[s];
    }
  } else {
    det.noise_source = "robust estimate (10th percentile of the windowed variance)";
  }
  for (std::size_t d = 0; d < detectors.size(); ++d) {
    const double thr = det.threshold[detectors[d]];
    for (std::size_t i = 0; i < nw; ++i) {
      if (!(variances[d][i] < thr)) still_window[i] = 0;
    }
  }
  // A run is a chain of overlapping still windows, covering them all. Two chains that
  // merely touch (a jump between concatenated recordings) stay two runs.
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t i = 0; i < nw; ++i) {
    if (!still_window[i]) continue;
    if (!runs.empty() && i < runs.back().second) {
      runs.back().second = i + w;
    } else {
      runs.emplace_back(i, i + w);
    }
  }
  const Sensor reference = detectors.front();
  const auto gap_max = static_cast<std::size_t>(options.merge_gap_s * rec.rate_hz);
  std::vector<std::pair<std::size_t, std::size_t>> merged;
  for (const auto& run : runs) {
    if (!merged.empty() && run.first - merged.back().second <= gap_max) {
      const Eigen::Vector3d a = interval_mean(rec[reference], merged.back().first, merged.back().second);
      const Eigen::Vector3d b = interval_mean(rec[reference], run.first, run.second);
      const bool same = reference == Sensor::accelerometer ? angle_deg(a, b) <= options.merge_angle_deg : true;
      if (same) {
        merged.back().second = run.second;
        continue;
      }
    }
    merged.push_back(run);
  }
  const auto trim = static_cast<std::size_t>(std::lround(options.trim_s * rec.rate_hz));
  const auto min_len = static_cast<std::size_t>(std::ceil(options.min_static_s * rec.rate_hz));
  for (auto [begin, end] : merged) {
    // The recording's own ends are not transitions: trim only where motion was.
    if (begin > 0) begin += trim;
    if (end < n) end = end > trim ? end - trim : 0;
    if (end <= begin || end - begin < min_len) continue;
    StaticInterval interval;
    interval.begin = begin;
    interval.end = end;
    for (Sensor s : kAllSensors) {
      if (rec.has(s)) interval.mean[s] = interval_mean(rec[s], begin, end);
    }
    det.intervals.push_back(std::move(interval));
  }
  return det;
}

StaticOptions still_options_for(Sensor sensor, StaticOptions options) {
  // The gyroscope's bias wants samples where it, too, sees no rotation.
  if (sensor == Sensor::gyroscope) options.use_gyro = true;
  return options;
}

}  // namespace triax
