#include "triax/noise/allan_curve.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "triax/noise/allan.hpp"

namespace triax {
namespace {

Status check_inputs(std::size_t samples, double rate_hz, const AllanOptions& options) {
  if (!(rate_hz > 0)) return Error{"the Allan deviation needs the sample rate: a time column or --rate HZ"};
  if (options.per_decade < 1 || options.per_decade > 1000) {
    return Error{fmt::format("--per-decade {}: expected 1..1000", options.per_decade)};
  }
  if (samples < 5) return Error{fmt::format("only {} samples; the Allan deviation needs at least 5", samples)};
  if (options.spacing == TauSpacing::all) {
    // Every factor costs a pass over the samples.
    std::size_t top = (samples - 1) / 2;
    if (options.max_factor > 0) top = std::min(top, options.max_factor);
    if (static_cast<double>(top) * static_cast<double>(samples) > 2e10) {
      return Error{
          fmt::format("every averaging factor up to {} over {} samples is {:.1e} sums, hours of work: cap the "
                      "factors (--max-factor) or space them (octave, decade, or a count per decade)",
                      top, samples, static_cast<double>(top) * static_cast<double>(samples))};
    }
  }
  return Ok{};
}

// Never a non-finite deviation in the output: the sums overflowed on samples near the largest
// double (the streamed path cannot scale them first).
Status check_finite(const AllanCurve& c, const std::string& path) {
  for (std::size_t k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < c.adev[k].size(); ++i) {
      if (!std::isfinite(c.adev[k][i])) {
        return Error{
            fmt::format("{}: the Allan sums of axis {} overflow at tau {:g} s: samples near the largest "
                        "double (a spike of 1e300?); remove them or scale the data",
                        path, "xyz"[k], c.tau[i])};
      }
    }
  }
  return Ok{};
}

AllanCurve start_curve(Sensor sensor, double rate_hz, std::size_t samples, const std::vector<std::size_t>& factors) {
  AllanCurve c;
  c.sensor = sensor;
  c.rate_hz = rate_hz;
  c.samples = samples;
  c.m = factors;
  for (std::size_t m : factors) c.tau.push_back(static_cast<double>(m) / rate_hz);
  return c;
}

}  // namespace

Expected<AllanCurve> allan_of_recording(const io::Recording& rec, Sensor sensor, const AllanOptions& options) {
  if (!rec.has(sensor)) return Error{fmt::format("{}: the file has no {} columns", rec.path, to_string(sensor))};
  const Eigen::Matrix3Xd& x = rec[sensor];
  const auto n = static_cast<std::size_t>(x.cols());
  if (auto s = check_inputs(n, rec.rate_hz, options); !s) return s.error();
  const auto factors = averaging_factors(n, options.spacing, options.per_decade, options.max_factor);
  AllanCurve curve = start_curve(sensor, rec.rate_hz, n, factors);
  std::vector<double> axis(n);
  for (int k = 0; k < 3; ++k) {
    // Samples beyond 1e100 would overflow the sums of squares: scaled by a power of two
    // (exact) and the deviation scaled back.
    const double largest = x.row(k).cwiseAbs().maxCoeff();
    const double scale = largest > 1e100 ? std::exp2(std::ceil(std::log2(largest))) : 1.0;
    for (std::size_t i = 0; i < n; ++i) axis[i] = x(k, static_cast<Eigen::Index>(i)) / scale;
    OverlappingAllan allan(factors, options.threads);
    allan.add(axis.data(), n);
    auto r = allan.result();
    for (double& d : r.deviation) d *= scale;
    curve.adev[static_cast<std::size_t>(k)] = std::move(r.deviation);
    curve.pairs = std::move(r.pairs);
  }
  if (auto s = check_finite(curve, rec.path); !s) return s.error();
  return curve;
}

Expected<AllanCurve> allan_of_npy(const io::NpyHeader& header, Sensor sensor, const std::array<int, 3>& columns,
                                  double rate_hz, const AllanOptions& options, const io::ProgressCallback& progress) {
  if (auto s = check_inputs(header.rows, rate_hz, options); !s) return s.error();
  const auto factors = averaging_factors(header.rows, options.spacing, options.per_decade, options.max_factor);
  AllanCurve curve = start_curve(sensor, rate_hz, header.rows, factors);
  const std::size_t ring_bytes = (2 * (factors.empty() ? 1 : factors.back()) + (1u << 16)) * sizeof(double);
  const std::size_t per_pass = std::max<std::size_t>(1, (std::size_t{1} << 30) / ring_bytes);
  for (std::size_t first = 0; first < 3; first += per_pass) {
    const std::size_t count = std::min<std::size_t>(per_pass, 3 - first);
    std::vector<OverlappingAllan> engines;
    std::vector<int> cols;
    for (std::size_t k = 0; k < count; ++k) {
      engines.emplace_back(factors, options.threads);
      cols.push_back(columns[first + k]);
    }
    const std::size_t passes = (3 + per_pass - 1) / per_pass;
    const std::size_t pass = first / per_pass;
    auto status = io::read_npy_columns(
        header, cols,
        [&](const std::vector<std::vector<double>>& block, std::size_t rows, std::size_t) {
          for (std::size_t k = 0; k < count; ++k) engines[k].add(block[k].data(), rows);
        },
        [&](std::uint64_t done, std::uint64_t total) {
          if (progress) progress(pass * total + done, passes * total);
        });
    if (!status) return status.error();
    for (std::size_t k = 0; k < count; ++k) {
      auto r = engines[k].result();
      curve.adev[first + k] = std::move(r.deviation);
      curve.pairs = std::move(r.pairs);
    }
  }
  if (auto s = check_finite(curve, header.path); !s) return s.error();
  return curve;
}

}  // namespace triax
