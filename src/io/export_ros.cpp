// ROS parameters for the two common places a calibration goes:
//   imu_calib (dpkoch/imu_calib, apply_calib's calib_file): the accelerometer as
//     corrected = SM * raw - bias (AccelCalib::applyCalib), keys SM (9, row by row) and bias;
//   imu_filter_madgwick (CCNYRoboticsLab/imu_tools): the magnetometer's hard iron, subtracted
//     from the field (ImuFilterRos::imuMagCallback: mag_compensated = mag - mag_bias), parameters
//     mag_bias_x, mag_bias_y, mag_bias_z in tesla.
// Neither holds the gyroscope (imu_calib takes its bias at start-up) or the magnetometer's soft
// iron; the whole of triax's calibration is written beside them under `triax`, for nodes of
// one's own. Units are REP 103's: m/s^2, rad/s, T.
#include "export_targets.hpp"

namespace triax::io::detail {
namespace {

std::string list(const Eigen::Vector3d& v) {
  return fmt::format("[{}, {}, {}]", number(v[0]), number(v[1]), number(v[2]));
}

std::string rows(const Eigen::Matrix3d& m) {
  return fmt::format("[{}, {}, {}]", list(m.row(0).transpose()), list(m.row(1).transpose()),
                     list(m.row(2).transpose()));
}

}  // namespace

Status ros_hold(TargetSensor& s, const ExportOptions&) {
  switch (s.sensor) {
    case Sensor::accelerometer:
      s.target_A = s.A;
      s.target_b = s.b;
      break;
    case Sensor::gyroscope:
      s.target_A = Eigen::Matrix3d::Identity();
      s.target_b = Eigen::Vector3d::Zero();
      s.dropped.emplace_back(std::string_view(
          "all of it (imu_calib estimates the gyroscope's bias at start-up, imu_filter_madgwick its drift); A and b "
          "are under triax"));
      break;
    case Sensor::magnetometer:
      s.target_A = Eigen::Matrix3d::Identity();
      s.target_b = s.b;
      if (!s.A.isIdentity(0))
        s.dropped.emplace_back(std::string_view("the soft iron A (imu_filter_madgwick holds the hard iron alone)"));
      break;
  }
  return Ok{};
}

std::string ros_file(const std::vector<TargetSensor>& sensors, const std::vector<DroppedError>& errors,
                     const ExportOptions&, const std::string& source) {
  std::string out = header_lines("#", ExportTarget::ros, source);
  out +=
      "# For imu_calib's apply_calib (calib_file: this file) and imu_filter_madgwick (rosparam load this\n"
      "# file into its namespace; under ROS 2, into its ros__parameters).\n";
  std::string triax = "triax:\n  convention: \"y = A (x - b)\"\n";
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const TargetSensor& s = sensors[i];
    out += "\n";
    out += dropped_lines("#", s, errors[i]);
    if (s.sensor == Sensor::accelerometer) {
      const Eigen::Matrix3d& SM = s.target_A;
      const Eigen::Vector3d bias = s.target_A * s.target_b;
      out += "# imu_calib: corrected = SM * raw - bias, m/s^2\nSM: [";
      for (int k = 0; k < 9; ++k) out += (k ? ", " : "") + number(SM(k / 3, k % 3));
      out += "]\nbias: " + list(bias) + "\n";
    }
    if (s.sensor == Sensor::magnetometer) {
      out += fmt::format("# imu_filter_madgwick: mag - mag_bias, T\nmag_bias_x: {}\nmag_bias_y: {}\nmag_bias_z: {}\n",
                         number(s.target_b[0]), number(s.target_b[1]), number(s.target_b[2]));
    }
    triax += fmt::format("  {}:\n    unit: \"{}\"\n    A: {}\n    b: {}\n", to_string(s.sensor), s.unit, rows(s.A),
                         list(s.b));
  }
  return out + "\n" + triax;
}

}  // namespace triax::io::detail
