// The gyroscope's scale and non-orthogonality (full A, in the accelerometer's frame)
// from the turns between still poses (Tedaldi, Pretto and Menegatti, ICRA 2014, as imu_tk
// does it): between two consecutive poses, integrate the calibrated rate
//   omega = A (w - b)
// into the rotation Delta from the first pose's body frame to the second (quaternion
// kinematics dq/dt = q (0, omega) / 2, classic fourth-order Runge-Kutta on the real
// timestamps, the rate taken linear between samples), and require that it turns the
// calibrated gravity direction of the first pose into that of the second:
//   r = g_to - Delta^T g_from   (3 components, 2 independent: both are unit vectors).
// b is the mean of the initial still period (known to far better than the turns tell).
// Ceres minimises sum |r|^2 over A from the best of a grid of scales s I (the grid composes
// runs of 8 samples as single rotations: a start needs no more); the standard
// errors are the covariance scaled by |r|^2 / (2 K - 9). Turns of a known angle about the
// vertical (Ferraris' revolutions), where given, add their residuals to the same problem.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"

namespace triax {

struct PoseTurn {
  std::size_t first = 0, last = 0;  // samples integrated: the end of one pose to the start of the next
  Eigen::Vector3d g_from, g_to;     // calibrated gravity directions (unit) of the two poses
};

// A turn of a known angle about the vertical (fit/gyro_known_turns): A v = angle axis.
struct KnownAngleTurn {
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();  // sum (w - b) dt, raw units x s
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();     // up, unit, accelerometer frame
  double angle_rad = 0.0;                              // signed
  double angle_std_rad = 0.0;                          // how far it may end from where it began
};

struct GyroRotationOptions {
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> bias_std;
  int max_iterations = 100;
  // Beside the pose turns: each residual (A v - angle axis) weighted by the pose turns' own
  // misfit (from a fit without them) over angle_std_rad, so both kinds count in one unit.
  std::vector<KnownAngleTurn> known_turns;

  // A finite bias (and standard error >= 0), at least one iteration; each known turn finite,
  // about a unit axis, with a standard error > 0.
  Status validate() const;
};

Expected<Calibration> fit_gyro_rotations(const Eigen::Matrix3Xd& gyro, const std::vector<double>& t_s,
                                         const std::vector<PoseTurn>& turns, const GyroRotationOptions& options);

}  // namespace triax
