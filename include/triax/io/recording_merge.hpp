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
// `base` already.
Expected<Recording> merge_by_time(const Recording& base, const std::vector<Recording>& others);

// The accelerometer's and the gyroscope's files on the time base of the denser one: the
// gyroscope's readings are integrated, so a slower accelerometer's stamps must not thin them.
Expected<Recording> merge_imu(const Recording& accelerometer, const Recording& gyroscope);

}  // namespace triax::io
