// The magnetometer's rotation into the accelerometer's frame. Each calibration alone
// fixes its own frame (only A^T A is observable), but at rest the angle between gravity
// and the field is the same in every pose (90 deg + the dip). So over the still poses
//   minimise  sum_k ( g_k . R h_k - c )^2
// over the rotation R (angle-axis) and c = -sin(dip), with g_k and h_k the unit
// calibrated gravity ("up", what the accelerometer reads at rest) and field directions.
// Solved by Ceres from the 24 axis-permuting rotations (the best is kept); standard errors
// of the three rotation angles (about the accelerometer's axes) and of the dip from the
// covariance scaled by the residual.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "triax/core/expected.hpp"

namespace triax {

struct MagAlignment {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();             // magnetometer frame to accelerometer frame
  Eigen::Vector3d rotation_std_deg = Eigen::Vector3d::Zero();  // about the x, y, z axes
  double dip_deg = 0.0;                                        // positive: the field points down (northern hemisphere)
  double dip_std_deg = 0.0;
  double residual_rms_deg = 0.0;  // spread of the gravity-field angle over the poses
};

Expected<MagAlignment> align_magnetometer(const std::vector<Eigen::Vector3d>& up,
                                          const std::vector<Eigen::Vector3d>& field);

}  // namespace triax
