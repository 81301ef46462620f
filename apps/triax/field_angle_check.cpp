#include "field_angle_check.hpp"

#include <optional>

#include "triax/fit/ellipsoid_li.hpp"
#include "triax/quality/gravity_field_angle.hpp"

namespace triax::cli {

bool add_gravity_field_angle(const io::Recording& rec, Calibration& mag, const Calibration* accel,
                             const QuadricScatter* scatter, const StillSamples* still) {
  if (!rec.has(Sensor::accelerometer) || !rec.has(Sensor::magnetometer)) return false;
  return add_gravity_field_angle(rec[Sensor::accelerometer], rec[Sensor::magnetometer], mag, accel, scatter, still);
}

bool add_gravity_field_angle(const Samples& a, const Samples& h, Calibration& mag, const Calibration* accel,
                             const QuadricScatter* scatter, const StillSamples* still) {
  if (!mag.magnetometer_quality) return false;
  if (mag.magnetometer_quality->model == MagModel::planar) return false;  // x_hat's third component is no field
  // li as fit_li fits it, without the fit statistics this check does not use (two more
  // passes over every sample).
  FitOptions fo;
  fo.reference = mag.reference;
  QuadricScatter own;
  if (!scatter) {
    own.add(h);
    scatter = &own;
  }
  const auto li = li_calibration(Sensor::magnetometer, *scatter, fo);
  if (!li) return false;
  std::optional<StillSamples> found;
  if (!still) {
    auto s = find_still_samples(a, accel);
    if (!s) return false;
    found = std::move(*s);
    still = &*found;
  }
  const auto angles = gravity_field_angles(a, h, *still, {&mag, &*li});
  if (!angles) return false;
  const GravityFieldAngle* ours = &(*angles)[0];
  const GravityFieldAngle* theirs = &(*angles)[1];
  MagnetometerQuality& q = *mag.magnetometer_quality;
  q.angle_samples = ours->samples;
  q.angle_mean_deg = ours->mean_deg;
  q.angle_spread_deg = ours->spread_deg;
  q.angle_spread_li_deg = theirs->spread_deg;
  q.angle_accelerometer = accel ? "calibrated" : "as recorded";
  return true;
}

}  // namespace triax::cli
