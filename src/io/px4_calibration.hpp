// The correction PX4 (v1.11 on) applied to a magnetometer before logging vehicle_magnetometer,
// as the log's parameters give it, so that its samples can be given back raw. From
// PX4/PX4-Autopilot src/lib/sensor_calibration/Magnetometer.cpp:
//   y = R (S ((d + power * comp) - offset)),  R = level(SENS_BOARD_{X,Y,Z}_OFF) * rot(ROT),
// S symmetric from CAL_MAGn_{X,Y,Z}SCALE and {X,Y,Z}ODIAG, offset CAL_MAGn_{X,Y,Z}OFF, ROT the
// slot's CAL_MAGn_ROT (an external magnetometer) or SENS_BOARD_ROT (CAL_MAGn_ROT = -1, internal),
// the slot n the one whose CAL_MAGn_ID is the device's. Internal header.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace triax::io::detail {

// A parameter's value as the log stands at a sample, if the log has it.
using ParameterLookup = std::function<std::optional<double>(const std::string& name)>;

struct Px4MagCorrection {
  int slot = 0;
  std::uint32_t device_id = 0;                             // CAL_MAGn_ID
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // R
  Eigen::Matrix3d scale = Eigen::Matrix3d::Identity();     // S
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  // d from y: S^-1 R^T y + offset.
  Eigen::Vector3d raw(const Eigen::Vector3d& y) const;
};

// The correction of device `id`, or of CAL_MAG_PRIME's device where the topic has no id (v1.11);
// nothing, with `why`, where no slot holds the device, its S is singular, or power compensation
// is on (the power it used is not in the parameters).
std::optional<Px4MagCorrection> px4_mag_correction(const ParameterLookup& parameter,
                                                   std::optional<std::uint32_t> device_id, std::string* why);

// PX4's enum Rotation (src/lib/conversion/rotation.h): the rotation from board to body of each
// value, roll, pitch and yaw applied as a 3-2-1 Euler sequence; nothing for a value not known.
std::optional<Eigen::Matrix3d> px4_rotation(int rotation);

}  // namespace triax::io::detail
