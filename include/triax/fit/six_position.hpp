// The paper's accelerometer calibration (section 2.4): six still poses, each axis up
// and down, with gravity as the reference.
//
// Each still sample gives  A a_m - b* = a_hat  with b* = A b and a_hat = +-g on one
// axis. Stacking rows [a_m^T, -1] beta = a_hat^T, beta = [A^T; b*^T] (4x3), solved by
// an orthogonal decomposition (column-pivoting Householder QR). Then A = beta(1:3)^T
// and b = A^-1 b*. The samples are centred first (a - mu); as the model has an
// intercept this changes only the conditioning: b = mu + A^-1 b*_centred.
// Each interval is assigned to the +-axis nearest to its mean, measured from the centre of
// a sphere through all interval means (raw counts may be offset far from zero; the sphere
// stays right when a direction is missing), or their per-axis midrange where the means do
// not span 3-D.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/fit/method.hpp"
#include "triax/static/static_detector.hpp"

namespace triax {

struct AxisAssignment {
  std::vector<int> direction;        // per interval: 0..5 for +x, -x, +y, -y, +z, -z
  std::vector<double> off_axis_deg;  // angle between the interval's mean and its axis
  std::array<int, 6> count{};        // intervals per direction
  std::string missing() const;       // e.g. "-y, +z"; empty when all six are there
};

AxisAssignment assign_axes(const std::vector<Eigen::Vector3d>& means);
// Six-position applies when all six directions are present, each within `max_deg`.
bool is_six_position(const AxisAssignment& a, double max_deg = 10.0);
// The expected reading of direction d for gravity g, e.g. (0, -g, 0) for -y.
Eigen::Vector3d axis_vector(int direction, double g);

Expected<Calibration> fit_six_position(const Eigen::Matrix3Xd& acc, const std::vector<StaticInterval>& intervals,
                                       const FitOptions& options);

// Every still sample with the expected reading of its interval's axis (for evaluation).
void six_position_samples(const Eigen::Matrix3Xd& acc, const std::vector<StaticInterval>& intervals, double g,
                          Eigen::Matrix3Xd& samples, Eigen::Matrix3Xd& expected);

}  // namespace triax
