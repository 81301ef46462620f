#include "triax/quality/residuals.hpp"

#include <cmath>

namespace triax {

double norm_rms(const Eigen::Matrix3Xd& x, double reference) {
  if (x.cols() == 0 || !(reference > 0)) return 0.0;
  const Eigen::ArrayXd e = 1.0 - x.colwise().norm().array().transpose() / reference;
  return std::sqrt(e.square().mean());
}

Eigen::Matrix3Xd apply(const Calibration& cal, const Eigen::Matrix3Xd& x) {
  return cal.A * (x.colwise() - cal.b);
}

double norm_rms(const Eigen::Matrix3Xd& x, const Calibration& cal) { return norm_rms(apply(cal, x), cal.reference); }

Eigen::Vector3d axis_rms(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& expected, const Calibration& cal) {
  if (x.cols() == 0) return Eigen::Vector3d::Zero();
  const Eigen::Matrix3Xd e = apply(cal, x) - expected;
  return (e.array().square().rowwise().mean()).sqrt();
}

}  // namespace triax
