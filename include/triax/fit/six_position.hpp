// The paper's accelerometer calibration (section 2.4): six still poses, each axis up
// and down, with gravity as the reference.
//
// Each still sample gives  A a_m - b* = a_hat  with b* = A b and a_hat = +-g on one
// axis. Stacking rows [a_m^T, -1] beta = a_hat^T, beta = [A^T; b*^T] (4x3), solved by
// an orthogonal decomposition (column-pivoting Householder QR). Then A = beta(1:3)^T
// and b = A^-1 b*. The samples are centred first (a - mu); as the model has an
// intercept this changes only the conditioning: b = mu + A^-1 b*_centred.
// Each interval is assigned to the +-axis nearest to its mean (static/pose_axes.hpp).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/fit/method.hpp"
#include "triax/static/pose_axes.hpp"
#include "triax/static/static_detector.hpp"

namespace triax {

Expected<Calibration> fit_six_position(const Eigen::Matrix3Xd& acc, const std::vector<StaticInterval>& intervals,
                                       const FitOptions& options);

}  // namespace triax
