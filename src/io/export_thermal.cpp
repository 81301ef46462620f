// A thermal calibration in the autopilots' terms, as their firmware applies it:
//   ArduPilot  AP_InertialSensor_TCal::correct_sensor (libraries/AP_InertialSensor/
//              AP_InertialSensor_tempcal.cpp): v -= p(T - tmid) - p(cal_temp - tmid), with
//              p(x) = (ACC1 + (ACC2 + ACC3 x) x) x * 1e-6, tmid = (TMIN + TMAX) / 2, T and
//              cal_temp (INS_ACCn_CALTEMP, INS_GYRn_CALTEMP) clamped to [TMIN, TMAX], before the
//              offsets and scales; ignored where tmid <= 0. m/s^2, rad/s.
//   PX4        TemperatureCompensation::calc_thermal_offsets_3D (src/modules/
//              temperature_compensation/): offset = X0 + X1 dT + X2 dT^2 + X3 dT^3, dT = clamp(T,
//              TMIN, TMAX) - TREF, subtracted before CAL_*_OFF (calibration::Accelerometer::Correct,
//              d - thermal - offset), for the device whose id TC_*n_ID holds, with TC_*_ENABLE 1.
// triax subtracts bias(T) - bias(T_cal) before b (core/thermal.hpp): a polynomial without its
// constant moved to the target's reference is exact, so both hold it all.
#include <cmath>

#include "export_targets.hpp"

namespace triax::io::detail {
namespace {

// The largest |change| over [T_min, T_max] of f(T), per axis.
template <class F>
Eigen::Vector3d largest_over_range(const ThermalCalibration& t, F f) {
  Eigen::Vector3d worst = Eigen::Vector3d::Zero();
  for (int g = 0; g <= 200; ++g) worst = worst.cwiseMax(f(t.T_min + (t.T_max - t.T_min) * g / 200.0).cwiseAbs());
  return worst;
}

std::string vector_words(const Eigen::Vector3d& v, const std::string& unit) {
  return fmt::format("{:.3g} {:.3g} {:.3g} {}", v[0], v[1], v[2], unit);
}

// The coefficients of x^1..x^3 about T0, zero beyond the fit's order.
std::array<Eigen::Vector3d, 3> about(const ThermalCalibration& t, double T0) {
  std::array<Eigen::Vector3d, 3> c{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (int a = 0; a < 3; ++a) {
    const auto shifted = shifted_polynomial(t.coefficients[static_cast<std::size_t>(a)], t.T_ref, T0);
    for (std::size_t k = 1; k < shifted.size() && k <= 3; ++k) c[k - 1][a] = shifted[k];
  }
  return c;
}

std::string ardupilot_line(const std::string& name, double value) {
  return fmt::format("{},{}\n", name, number(value));
}

std::string px4_line(const std::string& name, double value) {
  return fmt::format("1\t1\t{}\t{}\t9\n", name, number(value));
}

char px4_letter(Sensor s) { return s == Sensor::accelerometer ? 'A' : s == Sensor::gyroscope ? 'G' : 'M'; }

}  // namespace

std::vector<double> shifted_polynomial(const std::vector<double>& c, double T_ref, double T0) {
  const double d = T0 - T_ref;
  std::vector<double> a(c.size(), 0.0);
  // (x + d)^k = sum_j binom(k, j) x^j d^(k - j), with x = T - T0; c0 left out.
  for (std::size_t k = 1; k < c.size(); ++k) {
    double binom = 1.0;
    for (std::size_t j = 0; j <= k; ++j) {
      a[j] += c[k] * binom * std::pow(d, static_cast<double>(k - j));
      binom = binom * static_cast<double>(k - j) / static_cast<double>(j + 1);
    }
  }
  return a;
}

Status thermal_hold(TargetSensor& s, ExportTarget target, const ExportOptions& options) {
  const ThermalCalibration& t = *s.thermal;
  const double T_cal = s.calibration_temperature.value_or(t.T_ref);
  const Eigen::Vector3d span =
      largest_over_range(t, [&](double T) { return Eigen::Vector3d(t.bias_change(T) - t.bias_change(T_cal)); });
  const std::string range = fmt::format("{:.1f} to {:.1f} deg C", t.T_min, t.T_max);
  switch (target) {
    case ExportTarget::kalibr:
    case ExportTarget::ros:
      s.notes.push_back(
          fmt::format("the thermal calibration has no place here: leaving it out errs by up to {} over {}",
                      vector_words(span, s.unit), range));
      return Ok{};
    case ExportTarget::ardupilot: {
      if (options.instance < 0 || options.instance > 2) {
        return instance_out_of_range(options.instance, "ArduPilot has sensor slots 0, 1 and 2");
      }
      if (s.sensor == Sensor::magnetometer) {
        s.notes.push_back(
            fmt::format("ArduPilot has no thermal calibration of a compass: leaving it out errs by up "
                        "to {} over {}",
                        vector_words(span, s.unit), range));
        return Ok{};
      }
      if (0.5 * (t.T_min + t.T_max) <= 0) {
        return Error{fmt::format(
            "the {}'s thermal range {} has its middle at or below 0 deg C, where ArduPilot ignores INS_TCAL "
            "(AP_InertialSensor_TCal::correct_sensor): record up to a warmer temperature",
            to_string(s.sensor), range)};
      }
      s.notes.push_back(
          fmt::format("the thermal calibration is held exactly as INS_TCAL{} (its polynomial moved to "
                      "the middle of {})",
                      options.instance + 1, range));
      if (!s.static_held) {
        s.notes.emplace_back(
            std::string_view("INS_*_CALTEMP not written: ArduPilot's own offsets hold for the temperature it stored "
                             "with them"));
      } else if (!s.calibration_temperature) {
        s.notes.push_back(
            fmt::format("the static calibration's temperature is not known: CALTEMP set to T_ref "
                        "{:.2f} deg C",
                        t.T_ref));
      }
      if (s.sensor == Sensor::gyroscope && !s.static_held) {
        s.notes.emplace_back(
            std::string_view("the gyroscope's bias itself (c0) is for ArduPilot's gyro calibration at boot to set"));
      }
      return Ok{};
    }
    case ExportTarget::px4: {
      const int slots = s.sensor == Sensor::magnetometer ? 4 : 3;
      if (options.instance < 0 || options.instance >= slots) {
        return instance_out_of_range(options.instance, fmt::format("PX4 has {} thermal slots for the {} (0-{})", slots,
                                                                   to_string(s.sensor), slots - 1));
      }
      if (!s.device_id) {
        return Error{fmt::format(
            "the {}'s device id is not known, and PX4 applies TC_{}{}_* only to the device whose id TC_{}{}_ID "
            "holds: fit from a PX4 log's sensor_accel, sensor_gyro or sensor_mag, which state it",
            to_string(s.sensor), px4_letter(s.sensor), options.instance, px4_letter(s.sensor), options.instance)};
      }
      // PX4 publishes new offsets when the temperature has moved by over 1 deg C since the last
      // (TemperatureCompensation::update_offsets_*): the change over 1 deg C is what that leaves.
      const Eigen::Vector3d step = largest_over_range(
          t, [&](double T) { return Eigen::Vector3d(t.bias_change(std::min(T + 1.0, t.T_max)) - t.bias_change(T)); });
      s.notes.push_back(
          fmt::format("the thermal calibration is held exactly as TC_{}{}_*; PX4 moves its offsets "
                      "only after the temperature has changed by 1 deg C, which errs by up to {}",
                      px4_letter(s.sensor), options.instance, vector_words(step, s.unit)));
      if (!s.static_held && s.sensor == Sensor::gyroscope) {
        s.notes.emplace_back(
            std::string_view("TC_G*_X0 holds the whole bias at TREF: set CAL_GYRO*_*OFF to 0, as PX4's gyro "
                             "calibration does with thermal compensation on"));
      } else if (!s.static_held) {
        s.notes.push_back(
            fmt::format("TC_{}{}_X0 is 0: the offset at TREF stays in CAL_*_OFF, as calibrated at "
                        "TREF {:.2f} deg C",
                        px4_letter(s.sensor), options.instance, t.T_ref));
      }
      return Ok{};
    }
  }
  return Ok{};
}

std::string ardupilot_thermal_lines(const std::vector<TargetSensor>& sensors, const ExportOptions& options) {
  const TargetSensor* accel = nullptr;
  const TargetSensor* gyro = nullptr;
  for (const auto& s : sensors) {
    if (!s.thermal) continue;
    if (s.sensor == Sensor::accelerometer) accel = &s;
    if (s.sensor == Sensor::gyroscope) gyro = &s;
  }
  if (!accel && !gyro) return "";
  // One range for the IMU: where both fits hold.
  const double T_min = std::max(accel ? accel->thermal->T_min : -1e9, gyro ? gyro->thermal->T_min : -1e9);
  const double T_max = std::min(accel ? accel->thermal->T_max : 1e9, gyro ? gyro->thermal->T_max : 1e9);
  const double tmid = 0.5 * (T_min + T_max);
  const std::string p = fmt::format("INS_TCAL{}_", options.instance + 1);
  std::string out;
  if (accel && gyro &&
      (accel->thermal->T_min != gyro->thermal->T_min || accel->thermal->T_max != gyro->thermal->T_max)) {
    out += fmt::format(
        "\n# The accelerometer's ({:.2f} to {:.2f} deg C) and the gyroscope's ({:.2f} to {:.2f}) ranges differ:\n"
        "# ArduPilot's one TMIN..TMAX is where both hold; beyond it, each is clamped sooner than triax clamps it.\n",
        accel->thermal->T_min, accel->thermal->T_max, gyro->thermal->T_min, gyro->thermal->T_max);
  }
  out += fmt::format(
      "\n# thermal: v -= p(T - tmid) - p(CALTEMP - tmid), p(x) = (c1 + (c2 + c3 x) x) x * 1e-6, tmid = "
      "(TMIN + TMAX) / 2 = {}\n",
      number(tmid));
  out += ardupilot_line(p + "ENABLE", 1);
  out += ardupilot_line(p + "TMIN", T_min);
  out += ardupilot_line(p + "TMAX", T_max);
  for (const auto* s : {accel, gyro}) {
    const char* what = s == accel ? "ACC" : "GYR";
    const auto c = s ? about(*s->thermal, tmid) : std::array<Eigen::Vector3d, 3>{};
    for (int k = 0; k < 3; ++k) {
      for (int a = 0; a < 3; ++a) {
        out += ardupilot_line(fmt::format("{}{}{}_{}", p, what, k + 1, "XYZ"[a]),
                              s ? c[static_cast<std::size_t>(k)][a] * 1e6 : 0.0);
      }
    }
    if (s && s->static_held) {
      out += ardupilot_line(fmt::format("INS_{}{}_CALTEMP", what, options.instance + 1),
                            s->calibration_temperature.value_or(s->thermal->T_ref));
    }
  }
  return out;
}

std::string px4_thermal_lines(const TargetSensor& s, const ExportOptions& options) {
  const ThermalCalibration& t = *s.thermal;
  const std::string p = fmt::format("TC_{}{}_", px4_letter(s.sensor), options.instance);
  // X0: what the polynomial is at TREF (T_ref): bias(T_ref) - bias(T_cal) with a static
  // calibration beside, the whole bias for a gyroscope without, else 0.
  Eigen::Vector3d x0 = Eigen::Vector3d::Zero();
  if (s.static_held) {
    x0 = -t.bias_change(s.calibration_temperature.value_or(t.T_ref));
  } else if (t.constant_is_bias) {
    x0 = t.bias(t.T_ref);
  }
  std::string out =
      fmt::format("# thermal: offset = X0 + X1 dT + X2 dT^2 + X3 dT^3, dT = clamp(T) - TREF, {}\n", s.unit);
  out += fmt::format("1\t1\tTC_{}_ENABLE\t1\t6\n", px4_letter(s.sensor));
  out += fmt::format("1\t1\t{}ID\t{}\t6\n", p, *s.device_id);
  out += px4_line(p + "TREF", t.T_ref);
  out += px4_line(p + "TMIN", t.T_min);
  out += px4_line(p + "TMAX", t.T_max);
  const auto c = about(t, t.T_ref);
  for (int a = 0; a < 3; ++a) out += px4_line(fmt::format("{}X0_{}", p, a), x0[a]);
  for (int k = 0; k < 3; ++k) {
    for (int a = 0; a < 3; ++a)
      out += px4_line(fmt::format("{}X{}_{}", p, k + 1, a), c[static_cast<std::size_t>(k)][a]);
  }
  return out;
}

}  // namespace triax::io::detail
