// When an IMU recording of still poses joined by turns, still growing, has said enough
// (triax live --sensor imu): the accelerometer as fit/accel_determination judges it (every
// face up, the tilt error, the offset settled over the poses), and the gyroscope's scale and
// misalignment, from the turns between the poses, within a predicted rate error. Until then,
// what is lacking and what to do next: the face to rest it on, else the axis to turn about.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/fit/accel_determination.hpp"
#include "triax/fit/imu_calibration.hpp"

namespace triax {

// The gyroscope's rate error its standard errors predict, relative, worst case over rotations
// about its three axes, one sigma: at rate w about axis k the reading is x = A^-1 w e_k + b, and
// the errors of A move A (x - b) by w sqrt(sum_i sum_j A_std(i,j)^2 (A^-1)_jk^2); the bias is
// left out (it is the initial still period's, not the turns'). Infinite without errors.
double predicted_rate_error(const Calibration& gyroscope);
// The axis (0, 1, 2) whose rotations that worst case is about.
int worst_rate_axis(const Calibration& gyroscope);

// `imu`: calibrate_imu on the samples so far; `means`: the still poses' mean accelerometer
// readings (known when the fit fails too); `history`: the accelerometer fits before it, each
// on the poses it found.
Determination judge_imu_determination(const Expected<ImuCalibration>& imu, const std::vector<Eigen::Vector3d>& means,
                                      const FitHistory& history, const DeterminationLimits& limits);

}  // namespace triax
