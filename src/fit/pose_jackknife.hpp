// Honest standard errors for the accelerometer's fits over still poses (fit/accel_norm,
// fit/accel_poses). Their white figure, the covariance at the optimum scaled by the residual
// variance, treats every residual as independent; but what the model lacks (a small
// non-linearity, the g-sensitivity of the mount, a pose that was not quite still) is one
// error per pose, shared by all its samples, so `norm` over 10^4 samples of 30 poses claimed
// errors 4-7x too small on the Xsens recording. The delete-a-pose jackknife sees it: each pose
// is a block of fit/sandwich_covariance, and the reported covariance is the jackknife's with
// the white one as its floor. Internal header.
#pragma once

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "sandwich_covariance.hpp"
#include "triax/core/calibration.hpp"
#include "triax/fit/accel_norm.hpp"

namespace triax::detail {

// `samples` with `pose[i]` the pose of column i (0 .. poses - 1), the fit's upper-triangular
// entries and offset at the optimum, its loss (null: the square) and the white residual
// variance `sigma2`. Sets cal.A_std and cal.b_std; false (and nothing set) when the
// covariance cannot be formed.
inline bool set_pose_jackknife_errors(const Eigen::Matrix3Xd& samples, const std::vector<int>& pose, int poses,
                                      const double* upper, const double* b, double gravity,
                                      const ceres::LossFunction* loss, double sigma2, Calibration& cal) {
  using Jet = ceres::Jet<double, 9>;
  Jet uj[6], bj[3], r;
  for (int k = 0; k < 6; ++k) uj[k] = Jet(upper[k], k);
  for (int k = 0; k < 3; ++k) bj[k] = Jet(b[k], 6 + k);
  SandwichCovariance sandwich(9, loss, poses);
  for (Eigen::Index i = 0; i < samples.cols(); ++i) {
    NormResidual{samples.col(i), gravity}(uj, bj, &r);
    sandwich.add(r.a, r.v, pose[static_cast<std::size_t>(i)]);
  }
  const auto scaled = sandwich.scaled_inverse_information(sigma2);
  if (!scaled) return false;
  const Eigen::MatrixXd& white = *scaled;
  const auto jackknife = sandwich.block_jackknife();
  const Eigen::MatrixXd C = jackknife ? floor_covariance(white, *jackknife) : white;
  // Rows of A flipped to a positive diagonal (upper_matrix) flip their standard errors' sign
  // only, which the square root drops.
  Eigen::Matrix3d A_std = Eigen::Matrix3d::Zero();
  const int rows[6] = {0, 0, 0, 1, 1, 2}, cols[6] = {0, 1, 2, 1, 2, 2};
  for (int k = 0; k < 6; ++k) A_std(rows[k], cols[k]) = std::sqrt(std::max(0.0, C(k, k)));
  cal.A_std = A_std;
  cal.b_std = Eigen::Vector3d(std::sqrt(std::max(0.0, C(6, 6))), std::sqrt(std::max(0.0, C(7, 7))),
                              std::sqrt(std::max(0.0, C(8, 8))));
  const Eigen::Vector3d b_white(std::sqrt(white(6, 6)), std::sqrt(white(7, 7)), std::sqrt(white(8, 8)));
  const double ratio = cal.b_std->cwiseQuotient(b_white.cwiseMax(1e-300)).maxCoeff();
  cal.options["uncertainty"] =
      jackknife ? fmt::format(
                      "delete-a-pose jackknife over {} poses, white-noise floor; offset errors up to {:.2f}x "
                      "the white figure",
                      poses, ratio)
                : "white noise only (the jackknife over poses could not be formed)";
  return true;
}

}  // namespace triax::detail
