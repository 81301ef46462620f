// Sanity limits on a magnetometer fit, in the spirit of ArduPilot's compass calibrator
// (field 150-950 mGauss, offsets up to 1800 mGauss, a per-axis scale within 1/1.5..1.5).
// They are a vehicle's policy, not a property of a good fit: a QMC5883L's offset in raw
// counts is 6x its field and calibrates to 3 %, and so does the paper's worst case of 150 uT
// of hard iron. So a fit beyond them is kept with a warning that names the figure and the
// limit, and refused only when `strict` asks for ArduPilot's behaviour. The field limits need
// to know the unit; the others are unit-free.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/samples.hpp"

namespace triax {

struct MagBounds {
  bool enabled = true;
  bool strict = false;     // refuse a fit beyond the limits instead of warning
  double field_min = 0.0;  // fitted |h| in the output unit; 0 and 0: not checked
  double field_max = 0.0;
  double max_offset_ratio = 3.6;  // |A b| (the offset in field units) over the field
  double max_axis_ratio = 2.25;   // largest over smallest singular value of A
};

// The defaults, with field limits 15-95 uT when `unit` is one triax knows (uT, nT, mT,
// T, G or gauss, mG).
MagBounds default_mag_bounds(std::string_view unit);

// Every limit the calibration breaks, each as a sentence with the figure and the limit.
std::vector<std::string> mag_bound_violations(const Calibration& cal, const MagBounds& bounds);

// An Error naming the first limit broken when the bounds are strict; else the violations
// go into the calibration's warnings.
Status apply_mag_bounds(Calibration& cal, const MagBounds& bounds);

// No calibration at all, whatever the bounds: |x_hat| still spreading by a fifth or more
// about the field after the fit (`norm_rms_after`; a turned sensor leaves its noise, a few
// %). The cause from the samples' `spread` (RMS per axis about their mean) against
// `neighbour_noise` (RMS per axis of neighbouring samples' differences over sqrt 2): no more
// than it, the sensor never turned and its noise is all there is; more, the field was
// disturbed throughout.
Status check_fits_an_ellipsoid(double norm_rms_after, double spread, double neighbour_noise);

// The same from the samples themselves, in recording order.
Status check_fits_an_ellipsoid(const Samples& x, const Calibration& cal);

}  // namespace triax
