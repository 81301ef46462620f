// PX4's parameters, as its sensors module applies them (PX4/PX4-Autopilot,
// src/lib/sensor_calibration/, the Correct() of each):
//   Accelerometer  a = R ((d - thermal - CAL_ACCn_{X,Y,Z}OFF) .* CAL_ACCn_{X,Y,Z}SCALE), m/s^2;
//   Gyroscope      w = R (d - thermal - CAL_GYROn_{X,Y,Z}OFF), rad/s;
//   Magnetometer   m = R (S ((d + power * CAL_MAGn_COMP) - CAL_MAGn_{X,Y,Z}OFF)), gauss, S
//                  symmetric with diagonal CAL_MAGn_{X,Y,Z}SCALE and off-diagonal
//                  CAL_MAGn_{X,Y,Z}ODIAG (xy, xz, yz; Magnetometer::set_offdiagonal).
// R is the board or sensor rotation, applied after: the calibration is in the sensor's frame,
// as sensor_accel, sensor_gyro and sensor_mag log it. A calibration slot belongs to the
// device whose id CAL_*n_ID holds (calibration::FindCurrentCalibrationIndex).
// The file is QGroundControl's parameter file: "vehicle component name value type", tabs,
// type 9 a float, 6 an int32 (MAV_PARAM_TYPE). Thermal: TC_*, export_thermal.cpp.
#include <cmath>

#include "export_targets.hpp"

namespace triax::io::detail {
namespace {

std::string prefix(Sensor sensor, int instance) {
  switch (sensor) {
    case Sensor::accelerometer:
      return fmt::format("CAL_ACC{}_", instance);
    case Sensor::gyroscope:
      return fmt::format("CAL_GYRO{}_", instance);
    case Sensor::magnetometer:
      return fmt::format("CAL_MAG{}_", instance);
  }
  return "";
}

std::string line(const std::string& name, double value) {
  return fmt::format("1\t1\t{}\t{}\t9\n", name, number(value));
}

}  // namespace

Status px4_hold(TargetSensor& s, const ExportOptions& options) {
  const int slots = s.sensor == Sensor::magnetometer ? 4 : 3;
  if (options.instance < 0 || options.instance >= slots) {
    return instance_out_of_range(options.instance, fmt::format("PX4 has {} calibration slots for the {} (0-{})", slots,
                                                               to_string(s.sensor), slots - 1));
  }
  switch (s.sensor) {
    case Sensor::accelerometer:
      hold_per_axis(s, "PX4");
      break;
    case Sensor::gyroscope:
      hold_offset(s, "PX4");
      break;
    case Sensor::magnetometer:
      return hold_symmetric(s, "PX4");
  }
  return Ok{};
}

std::string px4_file(const std::vector<TargetSensor>& sensors, const std::vector<DroppedError>& errors,
                     const ExportOptions& options, const std::string& source) {
  std::string out = header_lines("#", ExportTarget::px4, source);
  out +=
      "# Load with QGroundControl (Vehicle Setup > Parameters > Tools > Load from file).\n"
      "# Not written: CAL_MAGn_COMP, CAL_*n_PRIO, CAL_*n_ROT; TC_* only from a thermal calibration.\n"
      "#\n# Vehicle-Id\tComponent-Id\tName\tValue\tType\n";
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const TargetSensor& s = sensors[i];
    const std::string p = prefix(s.sensor, options.instance);
    out += dropped_lines("#", s, errors[i]);
    if (s.thermal) out += px4_thermal_lines(s, options);
    if (!s.static_held) continue;
    if (s.device_id) {
      out += fmt::format("1\t1\t{}ID\t{}\t6\n", p, *s.device_id);
    } else {
      out += fmt::format(
          "# {}ID not written: the device id is not known (calibrate from the ULog's sensor_* topic to have it);\n"
          "# PX4 applies a slot only to the device whose id it holds.\n",
          p);
    }
    for (int k = 0; k < 3; ++k) out += line(fmt::format("{}{}OFF", p, "XYZ"[k]), s.target_b[k]);
    if (s.sensor == Sensor::accelerometer || s.sensor == Sensor::magnetometer) {
      for (int k = 0; k < 3; ++k) out += line(fmt::format("{}{}SCALE", p, "XYZ"[k]), s.target_A(k, k));
    }
    if (s.sensor == Sensor::magnetometer) {
      const Eigen::Vector3d off(s.target_A(0, 1), s.target_A(0, 2), s.target_A(1, 2));
      for (int k = 0; k < 3; ++k) out += line(fmt::format("{}{}ODIAG", p, "XYZ"[k]), off[k]);
    }
  }
  return out;
}

}  // namespace triax::io::detail
