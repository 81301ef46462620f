// The accelerometer's nine parameters from the means of its still poses, as imu_tk fits
// them: minimise  sum_k rho( |A (m_k - b)| - g )  over upper-triangular A (scale and
// non-orthogonality; the sensor x axis defines the frame) and b, with Ceres from li's
// ellipsoid of the means. One residual per pose: the pose mean averages the noise, so
// the residual's spread measures what the model misses, and the standard errors come
// from the covariance scaled by it (dof = poses - 9).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/fit/mag_ml.hpp"

namespace triax {

struct PoseFitOptions {
  double gravity = 1.0;
  std::string unit = "g";
  RobustLoss loss = RobustLoss::none;
  double loss_scale = 0.0;  // in the gravity unit; 0: 3 robust sigmas of the start
  int max_iterations = 100;

  // A finite gravity > 0, a finite loss scale >= 0, at least one iteration.
  Status validate() const;
};

Expected<Calibration> fit_accel_poses(const std::vector<Eigen::Vector3d>& means, const PoseFitOptions& options);

}  // namespace triax
