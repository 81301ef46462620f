// When an accelerometer recording of still poses that is still growing has said enough
// (triax live --sensor accel): the latest calibration (fit/calibrate, the still poses it
// found) calibrates, has a pose with each of the six faces up (each axis seen both ways up,
// so no offset or scale is extrapolated), predicts a tilt error within its limit, and has
// stopped moving: its offset agrees, within what the noise explains, with the fit on at most
// `settle_share` of the poses, by the same method. Until then, what is lacking, in words,
// and which pose to hold next.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/fit/mag_determination.hpp"

namespace triax {

// The tilt error the standard errors predict, worst case over the six faces up, one sigma,
// degrees: at rest with u up the reading is x = A^-1 g u + b, and the errors of A and b move
// x_hat = A (x - b) across u by sqrt(sum over the two other axes i of
// sum_j A_std(i,j)^2 (g A^-1 u)_j^2 + A(i,j)^2 b_std_j^2), over g. Infinite without errors.
double predicted_tilt_error_deg(const Calibration& cal);

// Which pose to hold next, from the still poses' mean readings: the first face none of them
// has up ("rest it still with -y pointing up"), a new pose between the faces when all six
// are there, or to hold still when there is none.
std::string pose_advice(const std::vector<Eigen::Vector3d>& means);

// The advice is empty once determined. `run`: fit/calibrate of the accelerometer on the samples so far; `means`: the
// mean readings of the still poses found in them (known when the fit fails too); `history`: the fits before it, each on
// the poses it found.
Determination judge_accel_determination(const Expected<CalibrationRun>& run, const std::vector<Eigen::Vector3d>& means,
                                        const FitHistory& history, const DeterminationLimits& limits);

}  // namespace triax
