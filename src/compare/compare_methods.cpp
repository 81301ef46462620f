#include "triax/compare/compare_methods.hpp"

#include <fmt/format.h>

#include "triax/fit/accel_norm.hpp"
#include "triax/fit/ellipsoid_li.hpp"
#include "triax/fit/frosio.hpp"
#include "triax/fit/merayo.hpp"
#include "triax/fit/six_position.hpp"
#include "triax/static/pose_axes.hpp"

namespace triax {

Expected<Comparison> compare_methods(const io::Recording& rec, Sensor sensor, const CalibrateOptions& options) {
  if (sensor == Sensor::gyroscope) return Error{"compare covers the accelerometer and the magnetometer"};
  if (auto valid = options.validate(); !valid) return valid.error();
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
  cmp.outcomes.push_back({"none", false, raw, Error{}, figures_of(raw, samples, expected_ptr)});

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
        outcome.figures = figures_of(*cal, samples, expected_ptr);
        outcome.calibration = std::move(*cal);
      } else {
        outcome.failure = cal.error();
      }
      cmp.outcomes.push_back(std::move(outcome));
    }
  }
  return cmp;
}

}  // namespace triax
