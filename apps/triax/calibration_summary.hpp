// The summary `calibrate` prints of one sensor's calibration (and `live` at its end).
#pragma once

#include <string>

#include "triax/fit/calibrate.hpp"

namespace triax::cli {

void print_calibration_summary(const CalibrationRun& run, const std::string& input);

}  // namespace triax::cli
