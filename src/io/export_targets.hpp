// What each export target holds of a sensor and how its file is written: one file per target
// (export_ardupilot.cpp, export_px4.cpp, export_kalibr.cpp, export_ros.cpp), and what they
// share (parameter_export.cpp). Internal header.
#pragma once

#include <fmt/format.h>

#include <string>
#include <vector>

#include "triax/io/parameter_export.hpp"

namespace triax::io::detail {

// Sets s.target_A, s.target_b (and s.frame), and says what is dropped; an error where the
// target cannot take the sensor at all.
Status ardupilot_hold(TargetSensor& s, const ExportOptions& options);
Status px4_hold(TargetSensor& s, const ExportOptions& options);
Status kalibr_hold(TargetSensor& s, const ExportOptions& options);
Status ros_hold(TargetSensor& s, const ExportOptions& options);

std::string ardupilot_file(const std::vector<TargetSensor>& sensors, const std::vector<DroppedError>& errors,
                           const ExportOptions& options, const std::string& source);
std::string px4_file(const std::vector<TargetSensor>& sensors, const std::vector<DroppedError>& errors,
                     const ExportOptions& options, const std::string& source);
std::string kalibr_file(const std::vector<TargetSensor>& sensors, const std::vector<DroppedError>& errors,
                        const ExportOptions& options, const std::string& source);
std::string ros_file(const std::vector<TargetSensor>& sensors, const std::vector<DroppedError>& errors,
                     const ExportOptions& options, const std::string& source);

// The thermal calibration as the target takes it (export_thermal.cpp): notes of what it holds
// and drops, with the error; an error where the target cannot take it (PX4 without a device
// id, ArduPilot with its middle temperature at or below 0 deg C, where it ignores the set).
Status thermal_hold(TargetSensor& s, ExportTarget target, const ExportOptions& options);
// sum_k>=1 c_k (T - T_ref)^k re-expanded about T0: a_0..a_K of sum_j a_j (T - T0)^j.
std::vector<double> shifted_polynomial(const std::vector<double>& c, double T_ref, double T0);
// ArduPilot's INS_TCALn_* for the accelerometer and gyroscope among `sensors` (one set per IMU),
// and INS_ACCn_CALTEMP / INS_GYRn_CALTEMP where the static calibration goes too.
std::string ardupilot_thermal_lines(const std::vector<TargetSensor>& sensors, const ExportOptions& options);
// PX4's TC_{A,G,M}n_* of one sensor, and TC_{A,G,M}_ENABLE.
std::string px4_thermal_lines(const TargetSensor& s, const ExportOptions& options);

// A = Q P: the rotation and the symmetric positive factor (nothing where det A <= 0).
struct Polar {
  Eigen::Matrix3d Q, P;
};
std::optional<Polar> polar(const Eigen::Matrix3d& A);
// M = L Q with L lower triangular of positive diagonal and Q a rotation (nothing where
// det M <= 0).
struct LowerRotation {
  Eigen::Matrix3d L, Q;
};
std::optional<LowerRotation> lower_times_rotation(const Eigen::Matrix3d& M);
// An offset and a scale per axis (the autopilots' accelerometers): A's cross-axis terms dropped.
void hold_per_axis(TargetSensor& s, const char* target);
// An offset alone (the autopilots' gyroscopes): A dropped.
void hold_offset(TargetSensor& s, const char* target);
// The magnetometer as a symmetric matrix and an offset (ArduPilot, PX4): A's rotation is
// dropped, or, for a magnetometer fitted alone, moved into s.frame as the fit's convention.
Status hold_symmetric(TargetSensor& s, const char* target);
// "ExportOptions::instance = N: {slots}" (the slot asked for is not one the target has).
Error instance_out_of_range(int instance, std::string_view slots);
// The angle of a rotation, in degrees.
double rotation_deg(const Eigen::Matrix3d& R);

// The comment lines every file opens with, and the ones stating what a sensor drops (`mark`
// starts a comment: "#").
std::string header_lines(std::string_view mark, ExportTarget target, const std::string& source);
std::string dropped_lines(std::string_view mark, const TargetSensor& s, const DroppedError& e);
// A number as the file should hold it: enough digits for a float32 parameter to round-trip.
inline std::string number(double v) { return fmt::format("{:.9g}", v); }

}  // namespace triax::io::detail
