#include "triax/io/parameter_export.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>
#include <map>

#include "export_targets.hpp"
#include "triax/core/version.hpp"

namespace triax::io {

std::optional<ExportTarget> export_target_named(std::string_view name) {
  if (name == "ardupilot") return ExportTarget::ardupilot;
  if (name == "px4") return ExportTarget::px4;
  if (name == "kalibr") return ExportTarget::kalibr;
  if (name == "ros") return ExportTarget::ros;
  return std::nullopt;
}

std::string_view to_string(ExportTarget target) {
  switch (target) {
    case ExportTarget::ardupilot:
      return "ardupilot";
    case ExportTarget::px4:
      return "px4";
    case ExportTarget::kalibr:
      return "kalibr";
    case ExportTarget::ros:
      return "ros";
  }
  return "";
}

namespace {

// SI units per named unit, per sensor: what an input or an output unit can be.
std::optional<double> si_per_unit(Sensor sensor, const std::string& name) {
  static const std::map<std::string, double> accel{{"m/s^2", 1.0}, {"m/s2", 1.0}, {"g", 9.80665}, {"mg", 9.80665e-3}};
  static const std::map<std::string, double> gyro{
      {"rad/s", 1.0}, {"deg/s", M_PI / 180}, {"dps", M_PI / 180}, {"mrad/s", 1e-3}};
  static const std::map<std::string, double> mag{{"T", 1.0},       {"mT", 1e-3},        {"uT", 1e-6},    {"nT", 1e-9},
                                                 {"G", 1e-4},      {"gauss", 1e-4},     {"Gauss", 1e-4}, {"mG", 1e-7},
                                                 {"mGauss", 1e-7}, {"milligauss", 1e-7}};
  const auto& table = sensor == Sensor::accelerometer ? accel : sensor == Sensor::gyroscope ? gyro : mag;
  auto it = table.find(name);
  if (it == table.end()) return std::nullopt;
  return it->second;
}

std::string known_units(Sensor sensor) {
  switch (sensor) {
    case Sensor::accelerometer:
      return "m/s^2, g, mg";
    case Sensor::gyroscope:
      return "rad/s, deg/s, mrad/s";
    case Sensor::magnetometer:
      return "T, mT, uT, nT, gauss, mGauss";
  }
  return "";
}

std::string target_unit(ExportTarget target, Sensor sensor) {
  if (sensor == Sensor::accelerometer) return "m/s^2";
  if (sensor == Sensor::gyroscope) return "rad/s";
  switch (target) {
    case ExportTarget::ardupilot:
      return "mGauss";
    case ExportTarget::px4:
      return "gauss";
    default:
      return "T";
  }
}

}  // namespace

namespace detail {

Error instance_out_of_range(int instance, std::string_view slots) {
  return refused_option("ExportOptions::instance", std::to_string(instance), std::string(slots));
}

}  // namespace detail

namespace {

// The option the raw unit is given with.
std::string raw_unit_option(Sensor s) { return fmt::format("ExportOptions::raw_units[{}]", to_string(s)); }

}  // namespace

Eigen::Vector3d TargetSensor::error(const Eigen::Vector3d& d) const {
  return target_A * (d - target_b) - frame * (A * (d - b));
}

DroppedError error_over_orientations(const TargetSensor& s) {
  // The readings of all orientations: d = A^-1 y + b over |y| = magnitude. The error is affine
  // in y, E y + e, so its mean square over the sphere is |y|^2 |E|_F^2 / 3 + |e|^2.
  const Eigen::Matrix3d A_inv = s.A.inverse();
  const Eigen::Vector3d e = s.error(s.b);
  const Eigen::Matrix3d E = (s.target_A - s.frame * s.A) * A_inv;
  const double magnitude = s.magnitude > 0 ? s.magnitude : 1.0;
  DroppedError out;
  out.rms = std::sqrt(magnitude * magnitude * E.squaredNorm() / 3 + e.squaredNorm());
  out.basis = s.magnitude > 0 ? fmt::format("over all orientations at {} {}", detail::number(s.magnitude), s.unit)
                              : fmt::format("over all directions of a 1 {} rate", s.unit);
  return out;
}

void RecordingError::add(const Eigen::Matrix3Xd& raw) {
  for (Eigen::Index i = 0; i < raw.cols(); ++i) sum_ += s_.error(s_.raw_to_unit * raw.col(i)).squaredNorm();
  n_ += static_cast<std::size_t>(raw.cols());
}

DroppedError RecordingError::result(const std::string& source) const {
  DroppedError out;
  out.rms = n_ > 0 ? std::sqrt(sum_ / static_cast<double>(n_)) : 0.0;
  out.basis = fmt::format("on {} ({} samples)", source, n_);
  return out;
}

Status ExportOptions::validate() const {
  if (!(update_rate_hz >= 0) || !std::isfinite(update_rate_hz)) {
    return Error{fmt::format("update rate {} Hz: expected a rate > 0 (0: not known)", update_rate_hz)};
  }
  if (rostopic.empty() || rostopic.front() != '/' || rostopic.find_first_of(" \t\n\"") != std::string::npos) {
    return Error{fmt::format("rostopic \"{}\": expected a ROS topic name, /like/this", rostopic)};
  }
  return Ok{};
}

Expected<std::vector<TargetSensor>> target_sensors(const CalibrationFile& file, ExportTarget target,
                                                   const ExportOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  std::vector<TargetSensor> out;
  for (Sensor sensor : kAllSensors) {
    const auto& cal = file[sensor];
    const auto& thermal = file.thermal[sensor];
    if (!cal && !thermal) continue;
    if (target == ExportTarget::kalibr && sensor == Sensor::magnetometer) continue;  // no magnetometer model
    const bool autopilot = target == ExportTarget::ardupilot || target == ExportTarget::px4;
    if (cal) {
      if (auto calibrated = cal->options.find("input_calibrated"); autopilot && calibrated != cal->options.end()) {
        return Error{fmt::format(
            "the {} was fitted to readings the firmware had calibrated already ({}): its parameters apply to the "
            "raw readings, so fit the raw stream instead (PX4: sensor_accel, sensor_gyro, sensor_mag; ArduPilot: "
            "ACC, GYR, MAG)",
            to_string(sensor), calibrated->second)};
      }
    }
    TargetSensor s;
    s.sensor = sensor;
    s.unit = target_unit(target, sensor);
    const std::string given = options.raw_units[sensor];
    const std::string recorded = cal ? cal->input_unit : thermal->unit;
    const std::string raw_name = given.empty() ? recorded : given;
    if (raw_name.empty()) {
      return (Message{} << fmt::format("the {}'s raw unit is not known (the calibration does not record it): give ",
                                       to_string(sensor))
                        << mention(raw_unit_option(sensor))
                        << fmt::format(" ({}), the unit of the readings it was fitted to", known_units(sensor)))
          .error(ErrorCode::bad_input);
    }
    const auto raw = si_per_unit(sensor, raw_name);
    if (!raw) {
      return invalid_option(raw_unit_option(sensor), raw_name, fmt::format("one of {}", known_units(sensor)));
    }
    const double unit = *si_per_unit(sensor, s.unit);
    s.raw_to_unit = *raw / unit;
    if (thermal) {
      s.thermal = *thermal;
      for (std::size_t a = 0; a < 3; ++a) {
        for (double& c : s.thermal->coefficients[a]) c *= s.raw_to_unit;
        for (double& c : s.thermal->coefficients_std[a]) c *= s.raw_to_unit;
      }
      s.thermal->unit = s.unit;
    }
    if (!cal && !autopilot) continue;  // Kalibr and ROS hold no thermal calibration
    if (!cal) {
      // The thermal part alone: the target's static parameters stay as they are.
      s.static_held = false;
      s.A = s.target_A = Eigen::Matrix3d::Identity();
      s.b = s.target_b = Eigen::Vector3d::Zero();
      s.device_id = thermal->device_id;
      if (auto held = detail::thermal_hold(s, target, options); !held) return held.error();
      out.push_back(std::move(s));
      continue;
    }
    // The calibrated unit: named, or the raw one where the fit kept the input's scale.
    const bool kept_input = cal->unit.empty() || cal->unit == "input units" || cal->unit == "input";
    const auto calibrated = kept_input ? raw : si_per_unit(sensor, cal->unit);
    if (!calibrated) {
      return Error{fmt::format("the {}'s calibrated unit \"{}\" is not one triax converts ({})", to_string(sensor),
                               cal->unit, known_units(sensor))};
    }
    // y_unit = A (x_m - b) * calibrated / unit with x_m = d * unit / raw.
    s.device_id = cal->device_id ? cal->device_id : thermal ? thermal->device_id : std::nullopt;
    s.calibration_temperature = cal->temperature;
    s.frame_free = sensor == Sensor::magnetometer && !cal->options.count("dip_deg");
    s.A = cal->A * (*calibrated / *raw);
    s.b = cal->b * s.raw_to_unit;
    s.magnitude = sensor == Sensor::gyroscope ? 0.0 : cal->reference * *calibrated / unit;
    if (sensor == Sensor::accelerometer && !(cal->reference > 0)) s.magnitude = 9.80665;
    if (!s.A.allFinite() || !s.b.allFinite() || std::abs(s.A.determinant()) == 0) {
      return Error{fmt::format("the {}'s A is singular or not finite: nothing to export", to_string(sensor))};
    }
    // Kalibr's gyroscope is in the accelerometer's frame.
    if (target == ExportTarget::kalibr && sensor == Sensor::gyroscope && !out.empty()) s.frame = out.front().frame;
    Status held = Ok{};
    switch (target) {
      case ExportTarget::ardupilot:
        held = detail::ardupilot_hold(s, options);
        break;
      case ExportTarget::px4:
        held = detail::px4_hold(s, options);
        break;
      case ExportTarget::kalibr:
        held = detail::kalibr_hold(s, options);
        break;
      case ExportTarget::ros:
        held = detail::ros_hold(s, options);
        break;
    }
    if (!held) return held.error();
    if (s.thermal) {
      if (auto t = detail::thermal_hold(s, target, options); !t) return t.error();
    }
    out.push_back(std::move(s));
  }
  if (out.empty()) return Error{fmt::format("the calibration holds no sensor {} takes", to_string(target))};
  return out;
}

std::string render_export(ExportTarget target, const std::vector<TargetSensor>& sensors,
                          const std::vector<DroppedError>& errors, const ExportOptions& options,
                          const std::string& source) {
  switch (target) {
    case ExportTarget::ardupilot:
      return detail::ardupilot_file(sensors, errors, options, source);
    case ExportTarget::px4:
      return detail::px4_file(sensors, errors, options, source);
    case ExportTarget::kalibr:
      return detail::kalibr_file(sensors, errors, options, source);
    case ExportTarget::ros:
      return detail::ros_file(sensors, errors, options, source);
  }
  return "";
}

namespace detail {

std::optional<Polar> polar(const Eigen::Matrix3d& A) {
  if (!(A.determinant() > 0)) return std::nullopt;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A.transpose() * A);
  const Eigen::Vector3d root = eig.eigenvalues().cwiseSqrt();
  Polar p;
  p.P = eig.eigenvectors() * root.asDiagonal() * eig.eigenvectors().transpose();
  p.Q = A * (eig.eigenvectors() * root.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose());
  return p;
}

std::optional<LowerRotation> lower_times_rotation(const Eigen::Matrix3d& M) {
  if (!(M.determinant() > 0)) return std::nullopt;
  // M^T = Q1 R1 (R1 upper) gives M = R1^T Q1^T.
  Eigen::HouseholderQR<Eigen::Matrix3d> qr(M.transpose());
  const Eigen::Matrix3d Q1 = qr.householderQ();
  const Eigen::Matrix3d R1 = qr.matrixQR().triangularView<Eigen::Upper>();
  LowerRotation out;
  out.L = R1.transpose();
  out.Q = Q1.transpose();
  // Signs: L's diagonal positive, moved into Q (both determinants then positive).
  const Eigen::Vector3d signs = out.L.diagonal().unaryExpr([](double v) { return v < 0 ? -1.0 : 1.0; });
  out.L = out.L * signs.asDiagonal();
  out.Q = signs.asDiagonal() * out.Q;
  return out;
}

void hold_per_axis(TargetSensor& s, const char* target) {
  s.target_A = s.A.diagonal().asDiagonal();
  s.target_b = s.b;
  if (!s.A.isDiagonal(0)) {
    s.dropped.push_back(fmt::format("the cross-axis terms of A ({} holds one scale per axis)", target));
  }
}

void hold_offset(TargetSensor& s, const char* target) {
  s.target_A = Eigen::Matrix3d::Identity();
  s.target_b = s.b;
  if (!s.A.isIdentity(0)) {
    s.dropped.push_back(
        fmt::format("the scale and misalignment A ({} holds the {}'s offset alone)", target, to_string(s.sensor)));
  }
}

Status hold_symmetric(TargetSensor& s, const char* target) {
  const auto p = polar(s.A);
  if (!p) {
    return Error{fmt::format(
        "the magnetometer's A has a negative determinant (a mirrored frame), which {}'s symmetric matrix cannot hold",
        target)};
  }
  s.target_A = p->P;
  s.target_b = s.b;
  const double angle = rotation_deg(p->Q);
  if (angle <= 1e-9) return Ok{};
  if (s.frame_free) {
    // The same field in a frame the fit did not fix: nothing is lost.
    s.frame = p->Q.transpose();
    s.notes.push_back(fmt::format(
        "A's rotation ({:.3g} deg) is not written: a fit of the magnetometer alone does not fix its frame, and {}'s "
        "symmetric matrix is the same fit",
        angle, target));
  } else {
    s.dropped.push_back(fmt::format(
        "the rotation of A into the accelerometer's frame ({:.3g} deg; {}'s matrix is symmetric)", angle, target));
  }
  return Ok{};
}

double rotation_deg(const Eigen::Matrix3d& R) {
  const double c = std::clamp((R.trace() - 1) / 2, -1.0, 1.0);
  return std::acos(c) * 180 / M_PI;
}

std::string header_lines(std::string_view mark, ExportTarget target, const std::string& source) {
  return fmt::format(
      "{0} Written by triax {1} (triax export {2}) from {3}.\n"
      "{0} triax's calibration is y = A (x - b); each sensor below says what this format cannot hold\n"
      "{0} and how large an error leaving it out makes.\n",
      mark, kVersion, to_string(target), source);
}

std::string dropped_lines(std::string_view mark, const TargetSensor& s, const DroppedError& e) {
  std::string notes;
  for (const auto& n : s.notes) notes += fmt::format("{} {}: {}.\n", mark, to_string(s.sensor), n);
  if (!s.static_held) return notes;  // its thermal calibration alone
  if (s.dropped.empty()) {
    return notes + fmt::format("{} {}: everything triax fitted is held (error {} {} {}).\n", mark, to_string(s.sensor),
                               number(e.rms), s.unit, e.basis);
  }
  std::string out = fmt::format("{} {}: not held: ", mark, to_string(s.sensor));
  for (std::size_t k = 0; k < s.dropped.size(); ++k) out += (k ? "; " : "") + s.dropped[k];
  out += fmt::format(".\n{} {}: the error this leaves: RMS {} {} {}.\n", mark, to_string(s.sensor), number(e.rms),
                     s.unit, e.basis);
  return notes + out;
}

}  // namespace detail
}  // namespace triax::io
