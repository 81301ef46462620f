#include "triax/fit/mag_bounds.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <string>

namespace triax {

MagBounds default_mag_bounds(std::string_view unit) {
  MagBounds b;
  // The unit's size in microtesla.
  double ut = 0;
  if (unit == "uT" || unit == "µT" || unit == "microtesla") ut = 1;
  if (unit == "nT") ut = 1e-3;
  if (unit == "mT") ut = 1e3;
  if (unit == "T") ut = 1e6;
  if (unit == "G" || unit == "gauss" || unit == "Gauss") ut = 100;
  if (unit == "mG" || unit == "mgauss" || unit == "milligauss") ut = 0.1;
  if (ut > 0) {
    b.field_min = 15 / ut;
    b.field_max = 95 / ut;
  }
  return b;
}

Status check_mag_bounds(const Calibration& cal, const MagBounds& bounds) {
  if (!bounds.enabled) return Ok{};
  const double H = cal.reference;
  if (bounds.field_max > 0 && cal.reference_estimated && (H < bounds.field_min || H > bounds.field_max)) {
    return Error{fmt::format(
        "the fitted field {:.4g} {} is outside {:.4g}..{:.4g} {} (the Earth's field anywhere): a wrong unit, a "
        "disturbed site or a bad recording (--field-range MIN,MAX or --no-bounds to accept it)",
        H, cal.unit, bounds.field_min, bounds.field_max, cal.unit)};
  }
  const double offset = (cal.A * cal.b).norm();
  if (offset > bounds.max_offset_ratio * H) {
    return Error{fmt::format(
        "the offset is {:.3g} {} ({:.1f}x the field; the limit is {:.1f}x): a magnet or a steel part close to the "
        "sensor, or raw unsigned counts (--max-offset RATIO or --no-bounds to accept it)",
        offset, cal.unit, offset / H, bounds.max_offset_ratio)};
  }
  const Eigen::Vector3d s = Eigen::JacobiSVD<Eigen::Matrix3d>(cal.A).singularValues();
  if (s[2] <= 0 || s[0] / s[2] > bounds.max_axis_ratio) {
    return Error{fmt::format(
        "the axes' scales differ by {:.2f}x (the limit is {:.2f}x): strong soft iron or a distorted recording "
        "(--max-axis-ratio R or --no-bounds to accept it)",
        s[2] > 0 ? s[0] / s[2] : INFINITY, bounds.max_axis_ratio)};
  }
  return Ok{};
}

}  // namespace triax
