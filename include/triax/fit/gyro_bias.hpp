// The paper's gyroscope calibration (section 2.3): without a rate table the scale is
// taken as ideal (A = I) and the bias is the mean of the readings while still.
// b_std assumes white noise: the per-axis standard deviation over sqrt(samples).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/static/static_detector.hpp"

namespace triax {

Expected<Calibration> fit_gyro_bias(const Eigen::Matrix3Xd& gyro, const std::vector<StaticInterval>& intervals,
                                    const std::string& unit);

}  // namespace triax
