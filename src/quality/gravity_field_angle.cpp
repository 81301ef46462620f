#include "triax/quality/gravity_field_angle.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "../core/has_avx2.hpp"
#include "batch_arccos.hpp"
#include "gravity_norms.hpp"
#include "kth_smallest.hpp"
#include "still_cosines.hpp"
#include "triax/core/two_halves.hpp"

namespace triax {
namespace {

// sqrt(A^T A): the symmetric matrix with A's stretch and no rotation.
Eigen::Matrix3d symmetric_part(const Eigen::Matrix3d& A) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A.transpose() * A);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
}

// The angle needs both sensors at the same instants.
Status same_instants(const Samples& acc, const Samples& mag) {
  if (acc.cols() == mag.cols()) return Ok{};
  return Error{fmt::format("{} accelerometer and {} magnetometer samples: the angle needs them at the same instants",
                           acc.cols(), mag.cols())};
}

}  // namespace

Expected<StillSamples> find_still_samples(const Samples& acc, const Calibration* accel, double still_tolerance) {
  StillSamples still;
  still.tolerance = still_tolerance;
  if (accel) still.A_g = accel->A, still.b_g = accel->b;
  const auto n = static_cast<std::size_t>(acc.cols());
  if (n == 0) return Error{"no samples for the angle between gravity and the field"};
  // The still samples: acceleration within the tolerance of its median norm. The norms are
  // written once, not zeroed first, and never copied: at 10^6 samples each fresh megabyte
  // costs more in page faults than the arithmetic.
  const auto norms = std::make_unique_for_overwrite<double[]>(n);
  in_two_halves(acc.cols(), Eigen::Index{100000}, [&](Eigen::Index first, Eigen::Index end) {
    detail::gravity_norms(acc, still, first, end - first, norms.get() + first);
  });
  const std::span<const double> all(norms.get(), n);
  const double median = detail::kth_smallest_nonnegative(all, n / 2);
  const auto is_still = [&](double norm) { return still.within(norm, median); };
  const auto count = static_cast<std::size_t>(std::count_if(all.begin(), all.end(), is_still));
  still.index.reserve(count);
  still.gravity_norm.reserve(count);
  for (std::size_t i = 0; i < n; ++i) {
    if (is_still(all[i])) {
      still.index.push_back(static_cast<Eigen::Index>(i));
      still.gravity_norm.push_back(all[i]);
    }
  }
  return still;
}

Expected<std::vector<GravityFieldAngle>> gravity_field_angles(const Samples& acc, const Samples& mag,
                                                              const StillSamples& still,
                                                              const std::vector<const Calibration*>& mag_cals) {
  if (auto s = same_instants(acc, mag); !s) return s.error();
  const bool avx2 = detail::has_avx2();
  const auto angle_of = [&](const Calibration& cal) {
    const Eigen::Matrix3d S = symmetric_part(cal.A);
    // Sums of the angles less the first one's: their spread is 1/60 of their mean on a good
    // calibration, and sum2 / n - mean^2 of the angles themselves would lose 3-4 digits.
    double pivot = NAN, sum = 0, sum2 = 0;
    std::size_t n = 0;
    // A stretch of samples at a time: their cosines, then their arccosines (each four at a
    // time where the processor has AVX2), then the sums. Sample after sample, each waited on
    // its square root, division and arccosine before the next began; over a stretch they
    // overlap.
    constexpr std::size_t kStretch = 256;
    double cosine[kStretch], degrees[kStretch];
    bool usable[kStretch];
    for (std::size_t first = 0; first < still.index.size(); first += kStretch) {
      const std::size_t m = std::min(kStretch, still.index.size() - first);
      detail::still_cosines(acc, mag, still, S, cal.b, first, m, cosine, usable, avx2);
      detail::batch_arccos(cosine, degrees, m);
      for (std::size_t t = 0; t < m; ++t) {
        if (!usable[t]) continue;
        const double deg = degrees[t] * 180 / M_PI;
        if (n == 0) pivot = deg;
        const double d = deg - pivot;
        sum += d, sum2 += d * d, ++n;
      }
    }
    GravityFieldAngle angle;
    angle.samples = n;
    if (n == 0) return angle;
    const double mean = sum / static_cast<double>(n);
    angle.mean_deg = pivot + mean;
    angle.spread_deg = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mean * mean));
    return angle;
  };
  // The calibrations are independent: half of them on another core when there are 10^4
  // still samples (an arccosine each), every sum in the same order as on one.
  std::vector<GravityFieldAngle> out(mag_cals.size());
  const std::size_t min_parallel = still.index.size() >= 10000 ? 2 : SIZE_MAX;
  in_two_halves(mag_cals.size(), min_parallel, [&](std::size_t first, std::size_t end) {
    for (std::size_t k = first; k < end; ++k) out[k] = angle_of(*mag_cals[k]);
  });
  for (const GravityFieldAngle& angle : out) {
    if (angle.samples < 100) {
      return Error{
          fmt::format("only {} still samples (acceleration within {:g} % of its median): too few for the angle "
                      "between gravity and the field",
                      angle.samples, 100 * still.tolerance)};
    }
  }
  return out;
}

Expected<std::vector<GravityFieldAngle>> gravity_field_angles(const Samples& acc, const Samples& mag,
                                                              const std::vector<const Calibration*>& mag_cals,
                                                              const Calibration* accel, double still_tolerance) {
  if (auto s = same_instants(acc, mag); !s) return s.error();  // before the search, which is the cost
  auto still = find_still_samples(acc, accel, still_tolerance);
  if (!still) return still.error();
  return gravity_field_angles(acc, mag, *still, mag_cals);
}

Expected<GravityFieldAngle> gravity_field_angle(const Samples& acc, const Samples& mag, const Calibration& mag_cal,
                                                const Calibration* accel, double still_tolerance) {
  auto angles = gravity_field_angles(acc, mag, {&mag_cal}, accel, still_tolerance);
  if (!angles) return angles.error();
  return angles->front();
}

}  // namespace triax
