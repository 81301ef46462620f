#include "triax/fit/mag_bounds.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <cmath>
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

std::vector<std::string> mag_bound_violations(const Calibration& cal, const MagBounds& bounds) {
  std::vector<std::string> broken;
  if (!bounds.enabled) return broken;
  const double H = cal.reference;
  if (bounds.field_max > 0 && cal.reference_estimated && (H < bounds.field_min || H > bounds.field_max)) {
    broken.push_back(fmt::format(
        "the fitted field {:.4g} {} is outside {:.4g}..{:.4g} {} (the Earth's field anywhere): a wrong unit, a "
        "disturbed site or a bad recording",
        H, cal.unit, bounds.field_min, bounds.field_max, cal.unit));
  }
  const double offset = (cal.A * cal.b).norm();
  if (offset > bounds.max_offset_ratio * H) {
    broken.push_back(fmt::format(
        "the offset is {:.3g} {} ({:.1f}x the field; the limit is {:.1f}x): a magnet or a steel part close to the "
        "sensor, or raw unsigned counts",
        offset, cal.unit, offset / H, bounds.max_offset_ratio));
  }
  const Eigen::Vector3d s = Eigen::JacobiSVD<Eigen::Matrix3d>(cal.A).singularValues();
  const double ratio = s[2] > 0 ? s[0] / s[2] : INFINITY;
  if (ratio > bounds.max_axis_ratio) {
    broken.push_back(
        fmt::format("the axes' scales differ by {:.2f}x (the limit is {:.2f}x): strong soft iron or a distorted "
                    "recording",
                    ratio, bounds.max_axis_ratio));
  }
  return broken;
}

Status apply_mag_bounds(Calibration& cal, const MagBounds& bounds) {
  const auto broken = mag_bound_violations(cal, bounds);
  if (broken.empty()) return Ok{};
  if (bounds.strict) return Error{broken.front() + " (the strict bounds refuse it)"};
  for (const auto& why : broken) cal.warnings.push_back(why + " (beyond the strict bounds; kept)");
  return Ok{};
}

Status check_fits_an_ellipsoid(double norm_rms_after, double spread, double neighbour_noise) {
  if (!(norm_rms_after > 0.2)) return Ok{};
  const std::string why =
      spread < 5 * neighbour_noise
          ? fmt::format(
                "the samples spread {:.3g} per axis about their mean, no more than neighbouring samples "
                "differ ({:.3g}): a sensor that was not turned, whose noise is all there is (a still "
                "recording?), or samples in no order; turn it through all orientations",
                spread, neighbour_noise)
          : std::string(
                "the field was disturbed throughout (a motor, a current, iron moving with the sensor?), or these are "
                "not a magnetometer's readings");
  return Error{fmt::format(
      "the samples do not lie on an ellipsoid: |x_hat| still spreads {:.0f} % after the fit (a calibration leaves "
      "the noise, a few %); {}",
      100 * norm_rms_after, why)};
}

Status check_fits_an_ellipsoid(const Samples& x, const Calibration& cal) {
  if (!(cal.stats.norm_rms_after > 0.2) || x.cols() < 2) return Ok{};
  const Eigen::Vector3d mean = x.rowwise().mean();
  const double spread = std::sqrt((x.colwise() - mean).squaredNorm() / (3.0 * static_cast<double>(x.cols())));
  const auto n = x.cols() - 1;
  const double noise = std::sqrt((x.rightCols(n) - x.leftCols(n)).squaredNorm() / (2.0 * 3.0 * static_cast<double>(n)));
  return check_fits_an_ellipsoid(cal.stats.norm_rms_after, spread, noise);
}

}  // namespace triax
