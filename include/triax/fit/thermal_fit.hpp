// Thermal calibration from one still recording that warms up or cools down.
//
// The still samples (fit/static_detector on the accelerometer and the gyroscope: what moved
// is left out) are averaged over short time bins; per sensor and axis the bins' means are
// fitted with a polynomial in (T - T_ref) by weighted least squares, each bin weighted by its
// sample count over the sensor's white-noise variance (the median variance within the bins).
// The coefficients' covariance is scaled by the reduced chi-square where the bins scatter more
// than white noise explains, and by the AR(1) factor (1 + rho) / (1 - rho) of the bins'
// residuals where they are correlated (drift), so that the errors hold on real sensors too.
//
// The order, where not given, is the lowest of 1..3 that no higher order beats: a higher
// order beats a lower one when it lowers the chi-square by more than chance gives its extra
// coefficients at the 0.001 level (the test the magnetometer's model choice uses), per axis;
// the sensor takes the largest order any axis needs.
#pragma once

#include <optional>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/core/thermal.hpp"
#include "triax/io/recording.hpp"
#include "triax/static/static_detector.hpp"

namespace triax {

struct ThermalOptions {
  int order = 0;                                // 0: chosen (1..3)
  std::optional<double> reference_temperature;  // default: the middle of the range fitted
  double min_span_c = 10.0;                     // refused below this
  double bin_s = 10.0;                          // samples averaged per bin
  double hysteresis_min_overlap_c = 5.0;        // warm-up and cool-down compared over at least this
  double model_test_level = 0.001;
  StaticOptions still;  // the still detection (use_gyro forced where there is a gyroscope)

  Status validate() const;
};

struct ThermalFit {
  std::vector<ThermalCalibration> sensors;
  std::size_t still_samples = 0;
  std::size_t moving_samples = 0;
  std::size_t intervals = 0;
  double T_min = 0.0, T_max = 0.0;  // over the still samples
};

// Needs a temperature per sample, timestamps or a rate, and each sensor asked for.
Expected<ThermalFit> fit_thermal(const io::Recording& recording, const std::vector<Sensor>& sensors,
                                 const ThermalOptions& options);

}  // namespace triax
