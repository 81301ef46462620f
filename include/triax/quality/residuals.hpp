// The paper's evaluation figures, shared by every method and by `evaluate`, so what a
// fit reports and what a user checks cannot drift apart.
#pragma once

#include <Eigen/Core>

#include "triax/core/calibration.hpp"
#include "triax/core/samples.hpp"

namespace triax {

// RMS of 1 - |x| / reference over the columns of x (raw data: the paper's "none").
double norm_rms(const Samples& x, double reference);
// RMS of 1 - |A (x - b)| / reference.
double norm_rms(const Samples& x, const Calibration& cal);
// Per-axis RMS of A (x - b) - expected, with expected one column per sample.
Eigen::Vector3d axis_rms(const Samples& x, const Samples& expected, const Calibration& cal);
Eigen::Matrix3Xd apply(const Calibration& cal, const Samples& x);

}  // namespace triax
