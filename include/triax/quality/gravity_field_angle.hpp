// An independent check of a magnetometer calibration where an accelerometer was recorded
// beside it. In a uniform field the angle between gravity and the field is the same in
// every orientation (90 deg plus the dip), so its spread over the still samples measures
// what is left of the calibration's error, with no reference needed.
//
// The magnetometer's A enters as its symmetric part sqrt(A^T A): a rotation of A (which
// the field alone cannot see, and which each method fixes by its own convention) turns
// every calibrated reading the same way and could only flatter or spoil the figure by
// convention. The accelerometer is used as given (calibrated by `accel`, when there is one).
//
// Still samples: those whose acceleration is within `still_tolerance` of its median norm
// (no rate is needed, so files without timestamps work); the turns' centripetal and
// linear accelerations tilt the measured "gravity" and would spread the angle by
// themselves.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/samples.hpp"

namespace triax {

struct GravityFieldAngle {
  std::size_t samples = 0;  // still samples used
  double mean_deg = 0.0;    // mean angle between gravity and the field
  double spread_deg = 0.0;  // its standard deviation over those samples
};

// The still samples of `acc`, found once for any number of magnetometer calibrations (and
// before any: they need the accelerometer only): their columns, in order, and gravity's
// norm at each, `accel` applied when given.
struct StillSamples {
  std::vector<Eigen::Index> index;
  std::vector<double> gravity_norm;
  Eigen::Matrix3d A_g = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b_g = Eigen::Vector3d::Zero();
  double tolerance = 0.02;
  // Gravity at column i of the accelerometer's samples, as the search saw it.
  Eigen::Vector3d gravity(const Samples& acc, Eigen::Index i) const { return A_g * (acc.col(i) - b_g); }
  // Whether gravity of norm `norm` is still, the median norm being `median`.
  bool within(double norm, double median) const { return std::abs(norm - median) <= tolerance * median; }
};
Expected<StillSamples> find_still_samples(const Samples& acc, const Calibration* accel = nullptr,
                                          double still_tolerance = 0.02);

// The angle for each magnetometer calibration over the still samples of `acc` (found by
// find_still_samples on it), in their order.
Expected<std::vector<GravityFieldAngle>> gravity_field_angles(const Samples& acc, const Samples& mag,
                                                              const StillSamples& still,
                                                              const std::vector<const Calibration*>& mag_cals);

// `acc` and `mag`: the same instants, one column each. Refused with fewer than 100 still
// samples.
Expected<GravityFieldAngle> gravity_field_angle(const Samples& acc, const Samples& mag, const Calibration& mag_cal,
                                                const Calibration* accel = nullptr, double still_tolerance = 0.02);

// The same for several magnetometer calibrations of the same samples (one finding of the
// still samples for all), in their order.
Expected<std::vector<GravityFieldAngle>> gravity_field_angles(const Samples& acc, const Samples& mag,
                                                              const std::vector<const Calibration*>& mag_cals,
                                                              const Calibration* accel = nullptr,
                                                              double still_tolerance = 0.02);

}  // namespace triax
