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

Expected<GravityFieldAngle> gravity_field_angle(const Samples& acc, const Samples& mag, const Calibration& mag_cal,
                                                const Calibration* accel, double still_tolerance) {
  if (acc.cols() != mag.cols()) {
    return Error{fmt::format("{} accelerometer and {} magnetometer samples: the angle needs them at the same instants",
                             acc.cols(), mag.cols())};
  }
  const Eigen::Matrix3Xd g = accel ? Eigen::Matrix3Xd(accel->A * (acc.colwise() - accel->b)) : Eigen::Matrix3Xd(acc);
  const Eigen::Matrix3Xd h = symmetric_part(mag_cal.A) * (mag.colwise() - mag_cal.b);
  std::vector<double> norms(static_cast<std::size_t>(g.cols()));
  for (Eigen::Index i = 0; i < g.cols(); ++i) norms[static_cast<std::size_t>(i)] = g.col(i).norm();
  if (norms.empty()) return Error{"no samples for the angle between gravity and the field"};
  std::vector<double> sorted = norms;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (Eigen::Index i = 0; i < g.cols(); ++i) {
    const double a = norms[static_cast<std::size_t>(i)], m = h.col(i).norm();
    if (!(std::abs(a - median) <= still_tolerance * median) || !(m > 0)) continue;
    const double c = std::clamp(g.col(i).dot(h.col(i)) / (a * m), -1.0, 1.0);
    const double deg = std::acos(c) * 180 / M_PI;
    sum += deg, sum2 += deg * deg, ++n;
  }
  if (n < 100) {
    return Error{
        fmt::format("only {} still samples (acceleration within {:g} % of its median): too few for the angle "
                    "between gravity and the field",
                    n, 100 * still_tolerance)};
  }
  GravityFieldAngle out;
  out.samples = n;
  out.mean_deg = sum / static_cast<double>(n);
  out.spread_deg = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - out.mean_deg * out.mean_deg));
  return out;
}

}  // namespace triax
