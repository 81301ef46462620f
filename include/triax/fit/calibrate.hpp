// One entry point per sensor: finds the still intervals where the method needs them,
// picks the method for Method::automatic, fits, and says what it did.
#pragma once

#include <optional>
#include <string>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/samples.hpp"
#include "triax/fit/mag_calibrator.hpp"
#include "triax/fit/method.hpp"
#include "triax/io/recording.hpp"
#include "triax/static/static_detector.hpp"

namespace triax {

struct CalibrateOptions {
  Method method = Method::automatic;
  FitOptions fit;  // reference 0: gravity 1 for the accelerometer, estimated field
  StaticOptions still;
  MagCalibratorOptions magnetometer;  // auto and ml (its `fit` is replaced by `fit` above)

  Status validate() const;
};

struct CalibrationRun {
  Calibration calibration;
  std::optional<StaticDetection> detection;  // when still intervals were used
  std::string method_reason;                 // why auto chose what it chose
};

Expected<CalibrationRun> calibrate(const io::Recording& recording, Sensor sensor, const CalibrateOptions& options);

// One concrete method on prepared data: six-position, norm and bias use `x` with its
// still `intervals`; the scalar methods (li, merayo, frosio) fit `samples`.
Expected<Calibration> fit_method(Method method, Sensor sensor, const Eigen::Matrix3Xd& x,
                                 const std::vector<StaticInterval>& intervals, const Eigen::Matrix3Xd& samples,
                                 const FitOptions& options);

// An Error unless every number of the calibration is finite: nothing non-finite is
// ever written.
Status check_finite(const Calibration& cal);

// The magnetometer from its samples alone (no still intervals): auto and ml are the
// trusted calibration of fit/mag_calibrator (with `trusted`'s model, loss and bounds);
// li, merayo and frosio the paper's methods on every sample (frosio without a reference
// takes li's field estimate).
Expected<Calibration> calibrate_magnetometer(const Samples& x, Method method, const FitOptions& options,
                                             const MagCalibratorOptions& trusted = {});

// The method `auto` stands for, given the still intervals (accelerometer only).
Method automatic_method(Sensor sensor, const std::vector<StaticInterval>& intervals);

}  // namespace triax
