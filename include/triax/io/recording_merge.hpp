// Sensors recorded in separate files, each with its own timestamps (imu_tk's data sets
// are like that), put on one time base: the first recording's. The others' readings are
// interpolated linearly at its timestamps (copied where the stamps agree); the result is
// cut to the time all of them cover.
#pragma once

#include <vector>

#include "triax/core/expected.hpp"
#include "triax/io/recording.hpp"

namespace triax::io {

// `base` and each of `others` need a time column. The sensors of `others` must not be in
// `base` already. The temperature is the base's, else the first of `others` that has one
// (a temperature stream alone, as ROS logs it, is such a recording).
Expected<Recording> merge_by_time(const Recording& base, const std::vector<Recording>& others);

// The accelerometer's and the gyroscope's files on the gyroscope's time base. Its readings
// are integrated and their scatter at rest sets the bias's standard error, so they are
// never interpolated; the accelerometer is used through pose means, whose standard errors
// come from the fit's residual and so do not depend on how many samples they average.
Expected<Recording> merge_imu(const Recording& accelerometer, const Recording& gyroscope);

}  // namespace triax::io
