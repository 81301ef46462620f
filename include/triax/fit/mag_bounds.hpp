// Sanity limits on a magnetometer fit, in the spirit of ArduPilot's compass calibrator
// (field 150-950 mGauss, offsets up to 1800 mGauss, a per-axis scale within 1/1.5..1.5):
// a fit beyond them is more likely a bad recording than a real sensor, and is rejected
// with the reason. The field limits need to know the unit; the others are unit-free.
#pragma once

#include <string_view>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"

namespace triax {

struct MagBounds {
  bool enabled = true;
  double field_min = 0.0;  // fitted |h| in the output unit; 0 and 0: not checked
  double field_max = 0.0;
  double max_offset_ratio = 3.6;  // |A b| (the offset in field units) over the field
  double max_axis_ratio = 2.25;   // largest over smallest singular value of A
};

// The defaults, with field limits 15-95 uT when `unit` is one triax knows (uT, nT, mT,
// T, G or gauss, mG).
MagBounds default_mag_bounds(std::string_view unit);

// An Error naming the first limit the calibration breaks.
Status check_mag_bounds(const Calibration& cal, const MagBounds& bounds);

}  // namespace triax
