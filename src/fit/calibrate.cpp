#include "triax/fit/calibrate.hpp"

#include <fmt/format.h>

#include <cmath>

#include "triax/fit/accel_norm.hpp"
#include "triax/fit/ellipsoid_li.hpp"
#include "triax/fit/frosio.hpp"
#include "triax/fit/gyro_bias.hpp"
#include "triax/fit/mag_bounds.hpp"
#include "triax/fit/merayo.hpp"
#include "triax/fit/six_position.hpp"
#include "triax/quality/residuals.hpp"

namespace triax {
namespace {

bool method_allowed(Sensor sensor, Method method) {
  for (Method m : methods_for(sensor)) {
    if (m == method) return true;
  }
  return false;
}

}  // namespace

Method automatic_method(Sensor sensor, const std::vector<StaticInterval>& intervals) {
  switch (sensor) {
    case Sensor::gyroscope:
      return Method::bias;
    case Sensor::magnetometer:
      return Method::ml;
    case Sensor::accelerometer:
      return is_six_position(assign_axes(interval_means(intervals, Sensor::accelerometer))) ? Method::six_position
                                                                                            : Method::norm;
  }
  return Method::li;
}

namespace {

Expected<CalibrationRun> calibrate_unchecked(const io::Recording& rec, Sensor sensor, const CalibrateOptions& options) {
  if (!rec.has(sensor)) return Error{fmt::format("{}: the file has no {} columns", rec.path, to_string(sensor))};
  if (!method_allowed(sensor, options.method)) {
    return Error{fmt::format("method {} does not apply to the {}", to_string(options.method), to_string(sensor))};
  }
  CalibrationRun run;
  FitOptions fit = options.fit;
  const Eigen::Matrix3Xd& x = rec[sensor];
  Method method = options.method;

  if (sensor == Sensor::magnetometer) {
    if (method == Method::automatic) {
      run.method_reason = "ml: li refined geometrically, with coverage, model choice and bounds";
    }
    auto cal = calibrate_magnetometer(x, method, fit, options.magnetometer);
    if (!cal) return cal.error();
    run.calibration = std::move(*cal);
    return run;
  }

  auto detection = detect_static(rec, still_options_for(sensor, options.still));
  if (!detection) return detection.error();
  const auto& intervals = detection->intervals;
  if (sensor == Sensor::gyroscope) {
    auto cal = fit_gyro_bias(x, intervals, fit.unit);
    if (!cal) return cal.error();
    run.calibration = std::move(*cal);
    if (method == Method::automatic) run.method_reason = "bias: the paper's gyroscope calibration";
    run.detection = std::move(*detection);
    return run;
  }

  if (!(fit.reference > 0)) fit.reference = 1.0;
  if (method == Method::automatic) {
    method = automatic_method(sensor, intervals);
    run.method_reason =
        method == Method::six_position
            ? "six-position: the still poses are the six axis-aligned ones"
            : fmt::format("norm: the {} still poses are not the six axis-aligned ones", intervals.size());
  }
  const bool scalar = method != Method::six_position && method != Method::norm;
  if (scalar && intervals.size() < kMinNormPoses) {
    return Error{fmt::format("{} needs at least {} still poses spread over the sphere; found {}", to_string(method),
                             kMinNormPoses, intervals.size())};
  }
  // The ellipsoid methods on the still samples, as the paper compares them.
  Expected<Calibration> cal =
      fit_method(method, sensor, x, intervals, scalar ? still_samples(x, intervals) : Eigen::Matrix3Xd(), fit);
  if (cal && scalar) cal->intervals = intervals.size();
  if (!cal) return cal.error();
  run.calibration = std::move(*cal);
  run.detection = std::move(*detection);
  return run;
}

}  // namespace

Expected<Calibration> fit_method(Method method, Sensor sensor, const Eigen::Matrix3Xd& x,
                                 const std::vector<StaticInterval>& intervals, const Eigen::Matrix3Xd& samples,
                                 const FitOptions& options) {
  switch (method) {
    case Method::six_position:
      return fit_six_position(x, intervals, options);
    case Method::norm:
      return fit_accel_norm(x, intervals, options);
    case Method::li:
      return fit_li(sensor, samples, options);
    case Method::merayo:
      return fit_merayo(sensor, samples, options);
    case Method::frosio:
      return fit_frosio(sensor, samples, options);
    case Method::bias:
      return fit_gyro_bias(x, intervals, options.unit);
    case Method::ml:
      return calibrate_magnetometer(samples, method, options);
    case Method::automatic:
      break;
  }
  return Error{"fit_method needs a concrete method, not auto"};
}

Expected<Calibration> calibrate_magnetometer(const Samples& x, Method method, const FitOptions& options,
                                             const MagCalibratorOptions& trusted) {
  if (method != Method::automatic && method != Method::li && method != Method::merayo && method != Method::frosio &&
      method != Method::ml) {
    return Error{fmt::format("method {} does not apply to the magnetometer", to_string(method))};
  }
  Expected<Calibration> cal = [&]() -> Expected<Calibration> {
    if (method == Method::automatic || method == Method::ml) {
      MagCalibratorOptions o = trusted;
      o.fit = options;
      MagCalibrator calibrator(o);
      calibrator.add(x);
      return calibrator.finish();
    }
    FitOptions fit = options;
    if (method == Method::frosio && !(fit.reference > 0)) {
      // Frosio needs |h|; without --field take li's estimate, as the other methods report.
      auto li = fit_li(Sensor::magnetometer, x, fit);
      if (!li) return li.error();
      fit.reference = li->reference;
    }
    return method == Method::merayo   ? fit_merayo(Sensor::magnetometer, x, fit)
           : method == Method::frosio ? fit_frosio(Sensor::magnetometer, x, fit)
                                      : fit_li(Sensor::magnetometer, x, fit);
  }();
  if (!cal) return cal;
  cal->reference_estimated = !(options.reference > 0);
  if (auto s = check_finite(*cal); !s) return s.error();
  if (auto s = check_fits_an_ellipsoid(x, *cal); !s) return s.error();
  return cal;
}

Status check_finite(const Calibration& cal) {
  const bool finite = cal.A.allFinite() && cal.b.allFinite() && std::isfinite(cal.reference) &&
                      (!cal.A_std || cal.A_std->allFinite()) && (!cal.b_std || cal.b_std->allFinite());
  if (!finite) {
    return Error{fmt::format("the {} fit ({}) produced non-finite numbers: the data is out of range or degenerate",
                             to_string(cal.sensor), cal.method)};
  }
  return Ok{};
}

Status CalibrateOptions::validate() const {
  if (auto valid = fit.validate(); !valid) return valid;
  if (auto valid = still.validate(); !valid) return valid;
  MagCalibratorOptions mag = magnetometer;
  mag.fit = fit;
  return mag.validate();
}

Expected<CalibrationRun> calibrate(const io::Recording& rec, Sensor sensor, const CalibrateOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  auto run = calibrate_unchecked(rec, sensor, options);
  if (!run) return run;
  if (auto s = check_finite(run->calibration); !s) return s.error();
  return run;
}

}  // namespace triax
