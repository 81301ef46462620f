// A calibration in the terms the systems users load it into: ArduPilot's and PX4's parameter
// files, Kalibr's IMU intrinsics (its scale-misalignment model) and ROS's imu_calib and
// imu_filter_madgwick parameters. Each target holds less than triax fits; what it cannot hold
// is named, and the error leaving it out makes is computed (on a recording, or over all
// orientations), never left for the user to discover.
//
// Every target applies y = target_A (d - target_b) to a reading d in its own unit (m/s^2,
// rad/s; gauss for PX4, milligauss for ArduPilot, tesla for ROS). triax's calibration, moved
// into those units, is y = A (d - b); what the target drops is the difference. A thermal
// calibration goes to ArduPilot's INS_TCAL* and PX4's TC_* exactly (a polynomial moved to the
// target's reference temperature); Kalibr and ROS have no place for it, and say so.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/io/calibration_json.hpp"

namespace triax::io {

enum class ExportTarget { ardupilot, px4, kalibr, ros };
std::optional<ExportTarget> export_target_named(std::string_view name);
std::string_view to_string(ExportTarget target);

struct ExportOptions {
  int instance = 0;  // the autopilot's sensor slot (ArduPilot 0-2, PX4 0-3)
  // The unit of each sensor's raw readings x_m, where the calibration does not record it
  // (an empty string: the calibration's input_unit).
  PerSensor<std::string> raw_units;
  std::string rostopic = "/imu0";  // Kalibr
  double update_rate_hz = 0;       // Kalibr; 0: not known

  // The slot's range is each target's (target_sensors says it).
  Status validate() const;
};

// One sensor as the target sees it.
struct TargetSensor {
  Sensor sensor = Sensor::accelerometer;
  std::string unit;             // the target's unit for d and y
  Eigen::Matrix3d A, target_A;  // triax's and what the target holds
  Eigen::Vector3d b, target_b;  // in `unit`
  double raw_to_unit = 1;       // d = raw_to_unit * x_m
  double magnitude = 0;         // |y| expected (gravity, the field); 0 for a gyroscope
  std::optional<std::uint32_t> device_id;
  std::vector<std::string> dropped;  // what the target cannot hold, in words
  std::vector<std::string> notes;    // what else a user should know of the conversion
  // A magnetometer fitted alone: the rotation of its A is the fit's convention, not a fact of
  // the sensor, so a target may take any (the symmetric factor).
  bool frame_free = false;
  // The target's frame where it differs from triax's (Kalibr): y_target = frame * y.
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
  // The thermal calibration, its coefficients in `unit` per deg C^k, where the file has one;
  // the temperature the static calibration was fitted at; and whether there is one at all.
  std::optional<ThermalCalibration> thermal;
  std::optional<double> calibration_temperature;
  bool static_held = true;  // false: the file has only this sensor's thermal calibration

  // The error of the target's output against triax's for a reading d: y_target - y, where the
  // target's frame is the same (a difference of frames is stated, not counted as an error).
  Eigen::Vector3d error(const Eigen::Vector3d& d) const;
};

// How large the error of what is dropped is, per sensor: RMS over a recording's samples, or
// over all orientations at the expected magnitude (for a gyroscope: per rad/s of rate).
struct DroppedError {
  double rms = 0;
  std::string basis;  // "on rec.csv (12000 samples)", "over all orientations at 9.80665 m/s^2"
};
DroppedError error_over_orientations(const TargetSensor& s);

// Accumulates the error over a recording's raw samples, block by block.
class RecordingError {
 public:
  explicit RecordingError(const TargetSensor& s) : s_(s) {}
  void add(const Eigen::Matrix3Xd& raw);
  DroppedError result(const std::string& source) const;

 private:
  const TargetSensor& s_;
  double sum_ = 0;
  std::size_t n_ = 0;
};

// The sensors of `file` the target takes, in its units, and what each drops. Errors: a unit
// that is not known, a sensor the target has no place for, an instance out of its range, a
// calibration the target's form cannot represent at all (ArduPilot: an accelerometer offset
// of exactly zero).
Expected<std::vector<TargetSensor>> target_sensors(const CalibrationFile& file, ExportTarget target,
                                                   const ExportOptions& options);

// The target's file, with the dropped terms and their errors (one per sensor, in the order of
// `sensors`) in its comments.
std::string render_export(ExportTarget target, const std::vector<TargetSensor>& sensors,
                          const std::vector<DroppedError>& errors, const ExportOptions& options,
                          const std::string& source);

}  // namespace triax::io
