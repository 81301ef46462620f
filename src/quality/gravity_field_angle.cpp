#include "triax/quality/gravity_field_angle.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

namespace triax {
namespace {

// sqrt(A^T A): the symmetric matrix with A's stretch and no rotation.
Eigen::Matrix3d symmetric_part(const Eigen::Matrix3d& A) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A.transpose() * A);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
}

}  // namespace

Expected<std::vector<GravityFieldAngle>> gravity_field_angles(const Samples& acc, const Samples& mag,
                                                              const std::vector<const Calibration*>& mag_cals,
                                                              const Calibration* accel, double still_tolerance) {
  if (acc.cols() != mag.cols()) {
    return Error{fmt::format("{} accelerometer and {} magnetometer samples: the angle needs them at the same instants",
                             acc.cols(), mag.cols())};
  }
  const Eigen::Matrix3d A_g = accel ? accel->A : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d b_g = accel ? accel->b : Eigen::Vector3d::Zero();
  const auto gravity = [&](Eigen::Index i) { return (A_g * (acc.col(i) - b_g)).eval(); };
  // The still samples: acceleration within the tolerance of its median norm.
  std::vector<double> norms(static_cast<std::size_t>(acc.cols()));
  for (Eigen::Index i = 0; i < acc.cols(); ++i) norms[static_cast<std::size_t>(i)] = gravity(i).norm();
  if (norms.empty()) return Error{"no samples for the angle between gravity and the field"};
  std::vector<double> sorted = norms;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::vector<Eigen::Index> still;
  for (Eigen::Index i = 0; i < acc.cols(); ++i) {
    if (std::abs(norms[static_cast<std::size_t>(i)] - median) <= still_tolerance * median) still.push_back(i);
  }
  std::vector<GravityFieldAngle> out;
  for (const Calibration* cal : mag_cals) {
    const Eigen::Matrix3d S = symmetric_part(cal->A);
    double sum = 0, sum2 = 0;
    std::size_t n = 0;
    for (const Eigen::Index i : still) {
      const Eigen::Vector3d h = S * (mag.col(i) - cal->b);
      const double a = norms[static_cast<std::size_t>(i)], m = h.norm();
      if (!(m > 0)) continue;
      const double c = std::clamp(gravity(i).dot(h) / (a * m), -1.0, 1.0);
      const double deg = std::acos(c) * 180 / M_PI;
      sum += deg, sum2 += deg * deg, ++n;
    }
    if (n < 100) {
      return Error{
          fmt::format("only {} still samples (acceleration within {:g} % of its median): too few for the angle "
                      "between gravity and the field",
                      n, 100 * still_tolerance)};
    }
    GravityFieldAngle angle;
    angle.samples = n;
    angle.mean_deg = sum / static_cast<double>(n);
    angle.spread_deg = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - angle.mean_deg * angle.mean_deg));
    out.push_back(angle);
  }
  return out;
}

Expected<GravityFieldAngle> gravity_field_angle(const Samples& acc, const Samples& mag, const Calibration& mag_cal,
                                                const Calibration* accel, double still_tolerance) {
  auto angles = gravity_field_angles(acc, mag, {&mag_cal}, accel, still_tolerance);
  if (!angles) return angles.error();
  return angles->front();
}

}  // namespace triax
