// ArduPilot's parameters, as its firmware applies them (ArduPilot/ardupilot, libraries/):
//   accelerometer  AP_InertialSensor_Backend::_rotate_and_correct_accel:
//                  a = diag(INS_ACCSCAL) (d - INS_ACCOFFS), m/s^2, in the sensor's frame;
//   gyroscope      _rotate_and_correct_gyro: w = d - INS_GYROFFS, rad/s;
//   magnetometer   AP_Compass_Backend::correct_field: m = M (s (d + COMPASS_OFS)), mGauss, M
//                  symmetric from COMPASS_DIA (diagonal) and COMPASS_ODI (xy, xz, yz), s the
//                  COMPASS_SCALE, used only within [1/1.5, 1.5] (Compass::have_scale_factor),
//                  in the frame after the compass's rotation (rotate_field);
//   thermal        INS_TCALn_* and INS_ACCn_CALTEMP, INS_GYRn_CALTEMP: export_thermal.cpp.
// An accelerometer offset of exactly zero reads as "not calibrated" (the pre-arm check), so
// it is never written.
#include <Eigen/LU>
#include <cmath>

#include "export_targets.hpp"

namespace triax::io::detail {
namespace {

constexpr double kLargestScale = 1.5;

// ArduPilot's name for a sensor's parameter: "INS_ACCOFFS_X", "INS_ACC2OFFS_X", "COMPASS_OFS3_X".
std::string name(Sensor sensor, const char* what, int instance, char axis) {
  const std::string n = instance == 0 ? std::string() : fmt::format("{}", instance + 1);
  std::string base;
  switch (sensor) {
    case Sensor::accelerometer:
      base = fmt::format("INS_ACC{}{}", n, what);
      break;
    case Sensor::gyroscope:
      base = fmt::format("INS_GYR{}{}", n, what);
      break;
    case Sensor::magnetometer:
      base = fmt::format("COMPASS_{}{}", what, n);
      break;
  }
  return axis ? fmt::format("{}_{}", base, axis) : base;
}

}  // namespace

Status ardupilot_hold(TargetSensor& s, const ExportOptions& options) {
  if (options.instance < 0 || options.instance > 2) {
    return instance_out_of_range(options.instance, "ArduPilot has sensor slots 0, 1 and 2");
  }
  switch (s.sensor) {
    case Sensor::accelerometer:
      if (s.b.isZero(0)) {
        return Error{
            "the accelerometer's offset is exactly zero, which ArduPilot reads as \"not calibrated\": fit the offset"};
      }
      hold_per_axis(s, "ArduPilot");
      break;
    case Sensor::gyroscope:
      hold_offset(s, "ArduPilot");
      break;
    case Sensor::magnetometer:
      return hold_symmetric(s, "ArduPilot");
  }
  return Ok{};
}

std::string ardupilot_file(const std::vector<TargetSensor>& sensors, const std::vector<DroppedError>& errors,
                           const ExportOptions& options, const std::string& source) {
  std::string out = header_lines("#", ExportTarget::ardupilot, source);
  out +=
      "# Load with Mission Planner (Config > Full Parameter List > Load from file) or MAVProxy\n"
      "# (param load FILE). Not written: COMPASS_MOT*; INS_TCAL* only from a thermal calibration.\n";
  const int k = options.instance;
  const auto axes = [&](Sensor sensor, const char* what, const Eigen::Vector3d& v) {
    std::string lines;
    for (int i = 0; i < 3; ++i) lines += fmt::format("{},{}\n", name(sensor, what, k, "XYZ"[i]), number(v[i]));
    return lines;
  };
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const TargetSensor& s = sensors[i];
    out += "\n";
    out += dropped_lines("#", s, errors[i]);
    if (!s.static_held) continue;  // its thermal calibration alone, below
    switch (s.sensor) {
      case Sensor::accelerometer:
        out += "# a = diag(INS_ACCSCAL) (d - INS_ACCOFFS), m/s^2\n";
        out += axes(s.sensor, "OFFS", s.target_b);
        out += axes(s.sensor, "SCAL", s.target_A.diagonal());
        break;
      case Sensor::gyroscope:
        out += "# w = d - INS_GYROFFS, rad/s\n";
        out += axes(s.sensor, "OFFS", s.target_b);
        break;
      case Sensor::magnetometer: {
        // s M = P: s makes M's determinant 1 (M keeps the field's size, as ArduPilot's own
        // calibrator leaves it) where s is within the range ArduPilot uses, else s = 1.
        double scale = std::cbrt(s.target_A.determinant());
        if (scale > kLargestScale || scale < 1 / kLargestScale) scale = 1.0;
        const Eigen::Matrix3d M = s.target_A / scale;
        out += "# m = M (s (d + COMPASS_OFS)), mGauss; M = [DIA_X ODI_X ODI_Y; ODI_X DIA_Y ODI_Z; ODI_Y ODI_Z DIA_Z]\n";
        out += axes(s.sensor, "OFS", -s.target_b);
        out += axes(s.sensor, "DIA", M.diagonal());
        out += axes(s.sensor, "ODI", Eigen::Vector3d(M(0, 1), M(0, 2), M(1, 2)));
        out += fmt::format("{},{}\n", name(s.sensor, "SCALE", k, 0), number(scale));
        break;
      }
    }
  }
  out += ardupilot_thermal_lines(sensors, options);
  return out;
}

}  // namespace triax::io::detail
