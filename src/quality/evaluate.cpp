#include "triax/quality/evaluate.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "triax/io/sensor_correction.hpp"
#include "triax/quality/residuals.hpp"
#include "triax/static/pose_axes.hpp"

namespace triax {
namespace {

Calibration identity_like(const Calibration& cal) {
  Calibration raw = cal;
  raw.method = "none";
  raw.A.setIdentity();
  raw.b.setZero();
  return raw;
}

}  // namespace

Figures figures_of(const Calibration& cal, const Eigen::Matrix3Xd& samples, const Eigen::Matrix3Xd* expected) {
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

SensorEvaluation evaluate_sensor(const io::Recording& rec, const Calibration& cal,
                                 const std::vector<StaticInterval>& still, const Eigen::Matrix3Xd* corrected) {
  SensorEvaluation ev;
  ev.sensor = cal.sensor;
  ev.reference = cal.reference;
  ev.six_position =
      cal.sensor == Sensor::accelerometer && is_six_position(assign_axes(interval_means(still, Sensor::accelerometer)));
  Eigen::Matrix3Xd expected;
  const auto pick = [&](const Eigen::Matrix3Xd& x) -> Eigen::Matrix3Xd {
    if (cal.sensor == Sensor::magnetometer) return x;
    if (!ev.six_position) return still_samples(x, still);
    Eigen::Matrix3Xd samples;
    six_position_samples(x, still, cal.reference, samples, expected);
    return samples;
  };
  const Eigen::Matrix3Xd samples = pick(rec[cal.sensor]);
  const Eigen::Matrix3Xd* expected_ptr = ev.six_position ? &expected : nullptr;
  ev.samples = static_cast<std::size_t>(samples.cols());
  ev.before = figures_of(identity_like(cal), samples, expected_ptr);
  ev.after = figures_of(cal, corrected ? pick(*corrected) : samples, expected_ptr);
  return ev;
}

ThermalDrift thermal_drift(const io::Recording& rec, const io::CalibrationFile& file, Sensor s,
                           const std::vector<StaticInterval>& still) {
  ThermalDrift d;
  const io::SensorCorrection full(file, s);
  io::CalibrationFile without = file;
  without.thermal[s].reset();
  const io::SensorCorrection static_only(without, s);
  const Eigen::Matrix3Xd& x = rec[s];
  const auto minute = static_cast<std::size_t>(std::max(1.0, std::round(60.0 * rec.rate_hz)));
  Eigen::Vector3d sum_before = Eigen::Vector3d::Zero(), sum_after = Eigen::Vector3d::Zero();
  d.T_min = std::numeric_limits<double>::infinity();
  d.T_max = -d.T_min;
  for (const auto& iv : still) {
    std::vector<Eigen::Vector3d> before, after;
    for (std::size_t begin = iv.begin; begin + minute <= iv.end; begin += minute) {
      Eigen::Vector3d b = Eigen::Vector3d::Zero(), a = Eigen::Vector3d::Zero();
      for (std::size_t i = begin; i < begin + minute; ++i) {
        const double T = rec.temperature[i];
        const Eigen::Vector3d raw = x.col(static_cast<Eigen::Index>(i));
        b += static_only(raw, std::nullopt);
        a += full(raw, std::isfinite(T) ? std::optional<double>(T) : std::nullopt);
        if (std::isfinite(T)) {
          d.T_min = std::min(d.T_min, T);
          d.T_max = std::max(d.T_max, T);
        }
      }
      before.push_back(b / static_cast<double>(minute));
      after.push_back(a / static_cast<double>(minute));
    }
    if (before.size() < 2) continue;
    for (const auto* means : {&before, &after}) {
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& m : *means) mean += m;
      mean /= static_cast<double>(means->size());
      Eigen::Vector3d& sum = means == &before ? sum_before : sum_after;
      for (const auto& m : *means) sum += (m - mean).cwiseAbs2();
    }
    d.minutes += before.size();
  }
  if (d.minutes > 0) {
    d.before = (sum_before / static_cast<double>(d.minutes)).cwiseSqrt();
    d.after = (sum_after / static_cast<double>(d.minutes)).cwiseSqrt();
  }
  return d;
}

Expected<Evaluation> evaluate(const io::Recording& rec, const io::CalibrationFile& file, const StaticOptions& still) {
  Evaluation out;
  bool any = false;
  for (Sensor s : kAllSensors) {
    const bool thermal = file.thermal[s] && rec.temperature.size() == rec.size();
    if (!rec.has(s) || (!file[s] && !thermal)) continue;
    any = true;
    std::vector<StaticInterval> intervals;
    const bool detectable = rec.has(Sensor::accelerometer) || rec.has(Sensor::gyroscope);
    if (s == Sensor::magnetometer && thermal && !detectable) {
      intervals.push_back({0, rec.size(), {}});  // a magnetometer alone: nothing tells movement
    } else if (s != Sensor::magnetometer || thermal) {
      // The same still intervals as the sensor's calibration used.
      auto det = detect_static(rec, still_options_for(s, still));
      if (!det) return det.error();
      if (det->intervals.empty()) return Error{fmt::format("{}: no still intervals found to evaluate on", rec.path)};
      intervals = det->intervals;
      if (!out.detection || s == Sensor::accelerometer) out.detection = std::move(*det);
    }
    std::optional<ThermalDrift> drift;
    std::optional<Eigen::Matrix3Xd> corrected;
    if (thermal) {
      drift = thermal_drift(rec, file, s, intervals);
      corrected = rec[s];
      const ThermalCalibration& t = *file.thermal[s];
      for (Eigen::Index i = 0; i < corrected->cols(); ++i) {
        const double T = rec.temperature[static_cast<std::size_t>(i)];
        if (std::isfinite(T)) corrected->col(i) -= t.correction(T, true, file[s] ? file[s]->temperature : std::nullopt);
      }
    }
    if (!file[s]) {
      SensorEvaluation ev;
      ev.sensor = s;
      ev.thermal_only = true;
      ev.samples = still_samples(rec[s], intervals).cols();
      ev.drift = drift;
      out.sensors.push_back(ev);
      continue;
    }
    const Calibration& cal = *file[s];
    if (s != Sensor::gyroscope && !(cal.reference > 0)) {
      return Error{fmt::format("the {} calibration has no reference magnitude", to_string(s))};
    }
    const std::vector<StaticInterval> used = s == Sensor::magnetometer ? std::vector<StaticInterval>{} : intervals;
    out.sensors.push_back(evaluate_sensor(rec, cal, used, corrected ? &*corrected : nullptr));
    out.sensors.back().drift = drift;
  }
  if (!any) {
    return (Message{} << rec.path
                      << ": has no columns of a sensor that the calibration file calibrates; "
                         "for a headerless x y z file name the sensor with "
                      << mention("LoadOptions::primary"))
        .error(ErrorCode::bad_input);
  }
  return out;
}

}  // namespace triax
