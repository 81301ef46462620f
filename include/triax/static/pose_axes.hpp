// The still poses' axes: which +-axis each pose's mean points along, whether the six of the
// paper's accelerometer calibration are all there, and the samples each pose holds with the
// reading it should give. Each interval is assigned to the +-axis nearest to its mean, measured
// from the centre of a sphere through all interval means (raw counts may be offset far from
// zero; the sphere stays right when a direction is missing), or their per-axis midrange where
// the means do not span 3-D. Used by the fits and by the evaluation alike.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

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
// "+x", "-x", ..., "-z" for direction 0..5.
const char* axis_name(int direction);
// The expected reading of direction d for gravity g, e.g. (0, -g, 0) for -y.
Eigen::Vector3d axis_vector(int direction, double g);

// Every still sample with the expected reading of its interval's axis (for evaluation).
void six_position_samples(const Eigen::Matrix3Xd& acc, const std::vector<StaticInterval>& intervals, double g,
                          Eigen::Matrix3Xd& samples, Eigen::Matrix3Xd& expected);

// All still samples of the intervals, side by side.
Eigen::Matrix3Xd still_samples(const Eigen::Matrix3Xd& x, const std::vector<StaticInterval>& intervals);

}  // namespace triax
