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

}  // namespace triax::io
