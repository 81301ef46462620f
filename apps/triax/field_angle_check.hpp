// The independent check of a magnetometer calibration where the accelerometer was recorded
// beside it: the spread of the angle between gravity and the field over the still samples
// (quality/gravity_field_angle), for the calibration and for li on the same samples, side
// by side. A use of the fits, so above them.
#pragma once

#include "triax/core/calibration.hpp"
#include "triax/fit/quadric_scatter.hpp"
#include "triax/io/recording.hpp"
#include "triax/quality/gravity_field_angle.hpp"

namespace triax::cli {

// Fills mag's quality with the check when `rec` holds both sensors (at the same instants) and
// enough still samples; `accel` calibrates the accelerometer first when given; `scatter`, li's
// sums over rec's magnetometer where they were taken already (a calibrator's); `still`, the
// still samples of rec's accelerometer (under `accel`) where they were found already. Returns
// whether it was done.
bool add_gravity_field_angle(const io::Recording& rec, Calibration& mag, const Calibration* accel,
                             const QuadricScatter* scatter = nullptr, const StillSamples* still = nullptr);

// The same with the accelerometer's and the magnetometer's samples at the same instants (those
// a StillSampleStream kept, `still` among them).
bool add_gravity_field_angle(const Samples& acc, const Samples& h, Calibration& mag, const Calibration* accel,
                             const QuadricScatter* scatter = nullptr, const StillSamples* still = nullptr);

}  // namespace triax::cli
