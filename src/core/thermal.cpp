#include "triax/core/thermal.hpp"

#include <algorithm>
#include <cmath>

namespace triax {

double ThermalCalibration::clamp(double T) const { return std::clamp(T, T_min, T_max); }

Eigen::Vector3d ThermalCalibration::bias_change(double T) const {
  const double u = clamp(T) - T_ref;
  Eigen::Vector3d change = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    const auto& c = coefficients[static_cast<std::size_t>(axis)];
    // Horner over c_order .. c1, then one more u: no c0.
    double sum = 0.0;
    for (std::size_t k = c.size(); k-- > 1;) sum = (sum + c[k]) * u;
    change[axis] = sum;
  }
  return change;
}

Eigen::Vector3d ThermalCalibration::bias_change_std(double T) const {
  const double u = clamp(T) - T_ref;
  Eigen::Vector3d std = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::MatrixXd& cov = covariance[static_cast<std::size_t>(axis)];
    if (cov.rows() == 0) continue;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(cov.rows());
    double power = 1.0;
    for (Eigen::Index k = 1; k < g.size(); ++k) g[k] = power *= u;
    std[axis] = std::sqrt(std::max(0.0, g.dot(cov * g)));
  }
  return std;
}

Eigen::Vector3d ThermalCalibration::bias(double T) const {
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();
  for (int axis = 0; axis < 3; ++axis) {
    const auto& c = coefficients[static_cast<std::size_t>(axis)];
    if (!c.empty()) c0[axis] = c[0];
  }
  return c0 + bias_change(T);
}

Eigen::Vector3d ThermalCalibration::correction(double T, bool static_follows, std::optional<double> T_cal) const {
  if (static_follows) return bias_change(T) - bias_change(T_cal.value_or(T_ref));
  return constant_is_bias ? bias(T) : bias_change(T);
}

}  // namespace triax
