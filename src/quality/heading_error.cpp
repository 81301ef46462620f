#include "triax/quality/heading_error.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace triax {

HeadingErrorPrediction predict_heading_error(const Calibration& cal, const Eigen::Matrix<double, 12, 12>& covariance) {
  const double H = cal.reference;
  const Eigen::Matrix3d A_inv = cal.A.inverse();
  double worst = 0;
  HeadingErrorPrediction p;
  // A Fibonacci spiral of directions: spacing ~ 4.5 degrees, ample for a smooth quadratic form.
  constexpr int kDirections = 2000;
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int i = 0; i < kDirections; ++i) {
    const double z = 1 - (2 * i + 1) / static_cast<double>(kDirections);
    const double r = std::sqrt(1 - z * z);
    const Eigen::Vector3d u(r * std::cos(golden * i), r * std::sin(golden * i), z);
    const Eigen::Vector3d offset = A_inv * (H * u);  // x - b
    Eigen::Matrix<double, 3, 12> J = Eigen::Matrix<double, 3, 12>::Zero();
    for (int row = 0; row < 3; ++row) J.block<1, 3>(row, 3 * row) = offset.transpose();
    J.rightCols<3>() = -cal.A;
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - u * u.transpose();
    const Eigen::Matrix3d S = P * J * covariance * J.transpose() * P;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(S);
    if (eig.eigenvalues()[2] > worst) {
      worst = eig.eigenvalues()[2];
      p.field = u;
      p.vertical = eig.eigenvectors().col(2);
    }
  }
  p.deg = std::sqrt(worst) / H * 180 / M_PI;
  return p;
}

}  // namespace triax
