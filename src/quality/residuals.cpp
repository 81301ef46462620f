#include "triax/quality/residuals.hpp"

#include <cmath>

namespace triax {

namespace {

// RMS of 1 - |A (x - b)| / reference, one pass, no temporaries.
double norm_rms_of(const Samples& x, const Eigen::Matrix3d& A, const Eigen::Vector3d& b, double reference) {
  if (x.cols() == 0 || !(reference > 0)) return 0.0;
  const double inv = 1.0 / reference;
  double sum = 0.0;
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const double e = 1.0 - (A * (x.col(i) - b)).norm() * inv;
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(x.cols()));
}

}  // namespace

double norm_rms(const Samples& x, double reference) {
  return norm_rms_of(x, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), reference);
}

Eigen::Matrix3Xd apply(const Calibration& cal, const Samples& x) { return cal.A * (x.colwise() - cal.b); }

double norm_rms(const Samples& x, const Calibration& cal) { return norm_rms_of(x, cal.A, cal.b, cal.reference); }

Eigen::Vector3d axis_rms(const Samples& x, const Samples& expected, const Calibration& cal) {
  if (x.cols() == 0) return Eigen::Vector3d::Zero();
  const Eigen::Matrix3Xd e = apply(cal, x) - expected;
  return (e.array().square().rowwise().mean()).sqrt();
}

}  // namespace triax
