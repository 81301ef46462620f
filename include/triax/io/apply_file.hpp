// `triax apply`: rewrites a recording with calibrated values in the sensor columns,
// keeping every other column, the header, comments and the row count exactly as they
// were. Streams line by line. Temperatures (a temp column) feed a thermal calibration.
#pragma once

#include <string>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/recording.hpp"

namespace triax::io {

struct ApplyResult {
  std::vector<Sensor> applied;  // sensors present in both the file and the calibration
  std::vector<Sensor> thermal;  // of those, the ones corrected for temperature too
  std::size_t rows = 0;
  std::vector<Error> warnings;  // a thermal calibration the file has no temperature for
};

Expected<ApplyResult> apply_to_file(const CalibrationFile& calibration, const std::string& input,
                                    const std::string& output, const LoadOptions& options);

}  // namespace triax::io
