#include "triax/quality/evaluate.hpp"

#include <fmt/format.h>

#include "triax/fit/accel_norm.hpp"
#include "triax/fit/ellipsoid_li.hpp"
#include "triax/fit/frosio.hpp"
#include "triax/fit/merayo.hpp"
#include "triax/fit/six_position.hpp"
#include "triax/quality/residuals.hpp"

namespace triax {
namespace {

Figures figures_for(const Calibration& cal, const Eigen::Matrix3Xd& samples, const Eigen::Matrix3Xd* expected) {
  Figures f;
  if (cal.sensor == Sensor::gyroscope) {
    f.still_rms = apply(cal, samples).array().square().rowwise().mean().sqrt();
    return f;
  }
  f.norm_rms = norm_rms(samples, cal);
  if (expected) {
    f.axis_rms = axis_rms(samples, *expected, cal);
    f.overall_rms = f.axis_rms->norm();
  }
  return f;
}

Calibration identity_like(const Calibration& cal) {
  Calibration raw = cal;
  raw.method = "none";
  raw.A.setIdentity();
  raw.b.setZero();
  return raw;
}

}  // namespace

SensorEvaluation evaluate_sensor(const io::Recording& rec, const Calibration& cal,
                                 const std::vector<StaticInterval>& still) {
  SensorEvaluation ev;
  ev.sensor = cal.sensor;
  ev.reference = cal.reference;
  const Eigen::Matrix3Xd& x = rec[cal.sensor];
  Eigen::Matrix3Xd samples, expected;
  const Eigen::Matrix3Xd* expected_ptr = nullptr;
  if (cal.sensor == Sensor::magnetometer) {
    samples = x;
  } else if (cal.sensor == Sensor::accelerometer &&
             is_six_position(assign_axes(interval_means(still, Sensor::accelerometer)))) {
    six_position_samples(x, still, cal.reference, samples, expected);
    expected_ptr = &expected;
    ev.six_position = true;
  } else {
    samples = still_samples(x, still);
  }
  ev.samples = static_cast<std::size_t>(samples.cols());
  ev.before = figures_for(identity_like(cal), samples, expected_ptr);
  ev.after = figures_for(cal, samples, expected_ptr);
  return ev;
}

Expected<Evaluation> evaluate(const io::Recording& rec, const io::CalibrationFile& file, const StaticOptions& still) {
  Evaluation out;
  bool any = false;
  for (Sensor s : kAllSensors) {
    if (!file[s] || !rec.has(s)) continue;
    any = true;
    std::vector<StaticInterval> intervals;
    if (s != Sensor::magnetometer) {
      // The same still intervals as the sensor's calibration used.
      auto det = detect_static(rec, still_options_for(s, still));
      if (!det) return det.error();
      if (det->intervals.empty()) return Error{fmt::format("{}: no still intervals found to evaluate on", rec.path)};
      intervals = det->intervals;
      if (!out.detection || s == Sensor::accelerometer) out.detection = std::move(*det);
    }
    const Calibration& cal = *file[s];
    if (s != Sensor::gyroscope && !(cal.reference > 0)) {
      return Error{fmt::format("the {} calibration has no reference magnitude", to_string(s))};
    }
    out.sensors.push_back(evaluate_sensor(rec, cal, intervals));
  }
  if (!any) {
    return Error{
        fmt::format("{}: has no columns of a sensor that the calibration file calibrates; "
                    "for a headerless x y z file name the sensor with --sensor",
                    rec.path)};
  }
  return out;
}

Expected<Comparison> compare_methods(const io::Recording& rec, Sensor sensor, const CalibrateOptions& options) {
  if (sensor == Sensor::gyroscope) return Error{"compare covers the accelerometer and the magnetometer"};
  if (!rec.has(sensor)) return Error{fmt::format("{}: the file has no {} columns", rec.path, to_string(sensor))};
  Comparison cmp;
  cmp.sensor = sensor;
  FitOptions fit = options.fit;
  const Eigen::Matrix3Xd& x = rec[sensor];
  Eigen::Matrix3Xd samples, expected;
  std::vector<StaticInterval> intervals;
  std::vector<Method> methods;
  if (sensor == Sensor::accelerometer) {
    auto det = detect_static(rec, options.still);
    if (!det) return det.error();
    intervals = det->intervals;
    if (!(fit.reference > 0)) fit.reference = 1.0;
    cmp.six_position = is_six_position(assign_axes(interval_means(intervals, Sensor::accelerometer)));
    if (cmp.six_position) {
      six_position_samples(x, intervals, fit.reference, samples, expected);
      methods.push_back(Method::six_position);
    } else {
      samples = still_samples(x, intervals);
    }
    methods.insert(methods.end(), {Method::norm, Method::li, Method::merayo, Method::frosio});
  } else {
    samples = x;
    if (!(fit.reference > 0)) {
      // One field strength for every method, so their figures compare: li's, centred.
      FitOptions li = fit;
      li.center = true;
      auto est = fit_li(sensor, x, li);
      if (!est) return est.error();
      fit.reference = est->reference;
      cmp.reference_estimated = true;
    }
    methods = {Method::li, Method::merayo, Method::frosio, Method::ml};
  }
  cmp.reference = fit.reference;
  cmp.samples = static_cast<std::size_t>(samples.cols());
  const Eigen::Matrix3Xd* expected_ptr = cmp.six_position ? &expected : nullptr;

  Calibration raw;
  raw.sensor = sensor;
  raw.method = "none";
  raw.reference = fit.reference;
  cmp.outcomes.push_back({"none", false, raw, "", figures_for(raw, samples, expected_ptr)});

  for (bool center : {false, true}) {
    FitOptions f = fit;
    f.center = center;
    for (Method m : methods) {
      MethodOutcome outcome;
      outcome.method = std::string(to_string(m));
      outcome.centered = center;
      Expected<Calibration> cal = fit_method(m, sensor, x, intervals, samples, f);
      if (cal) {
        if (auto finite = check_finite(*cal); !finite) cal = finite.error();
      }
      if (cal) {
        outcome.figures = figures_for(*cal, samples, expected_ptr);
        outcome.calibration = std::move(*cal);
      } else {
        outcome.failure = cal.error().message;
      }
      cmp.outcomes.push_back(std::move(outcome));
    }
  }
  return cmp;
}

}  // namespace triax
