// Kalibr's IMU intrinsics for its scale-misalignment model, as Kalibr's IccSensors.py
// (IccScaledMisalignedImu) writes and applies them (ethz-asl/kalibr,
// aslam_offline_calibration/kalibr/python/kalibr_imu_camera_calibration/IccSensors.py):
//   accelerometer  d = M_a a_i + b_a, M_a lower triangular (its design variable's mask);
//   gyroscope      d = M_g C_gyro_i w_i + A_g a_i + b_g, M_g lower triangular, C_gyro_i a rotation,
// with i the IMU frame (the accelerometer's: its x axis along the sensor's x, its y in the
// sensor's x-y plane) and the biases b estimated by Kalibr as random walks, so not written.
// triax's d = A^-1 y + b gives A^-1 = M_a R (the accelerometer frame i = R times triax's), and
// A_g^-1 R^T = M_g C_gyro_i for the gyroscope, both exact; R is written as T_i_b, the body
// frame being triax's.
#include <Eigen/LU>

#include "export_targets.hpp"

namespace triax::io::detail {
namespace {

std::string matrix_rows(const Eigen::Matrix3d& m, const std::string& indent) {
  std::string out;
  for (int r = 0; r < 3; ++r) {
    out += fmt::format("{}- [{}, {}, {}]\n", indent, number(m(r, 0)), number(m(r, 1)), number(m(r, 2)));
  }
  return out;
}

}  // namespace

Status kalibr_hold(TargetSensor& s, const ExportOptions&) {
  const std::string mirrored = fmt::format(
      "the {}'s A has a negative determinant (a mirrored frame), which Kalibr's lower-triangular M and rotation "
      "cannot hold",
      to_string(s.sensor));
  // The accelerometer sets the frame; the gyroscope comes with it in s.frame (identity alone).
  const Eigen::Matrix3d M = s.sensor == Sensor::accelerometer ? Eigen::Matrix3d(s.A.inverse())
                                                              : Eigen::Matrix3d(s.A.inverse() * s.frame.transpose());
  const auto lq = lower_times_rotation(M);
  if (!lq) return Error{mirrored};
  if (s.sensor == Sensor::accelerometer) s.frame = lq->Q;
  s.target_A = s.frame * s.A;
  s.target_b = Eigen::Vector3d::Zero();
  s.dropped.emplace_back(
      std::string_view("the offset b (Kalibr estimates the bias as a random walk; b is in the comments)"));
  return Ok{};
}

std::string kalibr_file(const std::vector<TargetSensor>& sensors, const std::vector<DroppedError>& errors,
                        const ExportOptions& options, const std::string& source) {
  std::string out = header_lines("#", ExportTarget::kalibr, source);
  out +=
      "# Kalibr's IMU yaml with the scale-misalignment intrinsics (as kalibr_calibrate_imu_camera\n"
      "# --imu-models scale-misalignment writes them). The noise terms are not here: take them from\n"
      "# triax allan --sensor gyro,accel --kalibr on a still recording. No magnetometer: Kalibr has no model.\n";
  Eigen::Matrix3d frame = Eigen::Matrix3d::Identity();
  for (const auto& s : sensors) {
    if (s.sensor == Sensor::accelerometer) frame = s.frame;
  }
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    out += dropped_lines("#", sensors[i], errors[i]);
    const Eigen::Vector3d b = sensors[i].b;
    out += fmt::format("#   {} b = [{}, {}, {}] {}\n", to_string(sensors[i].sensor), number(b[0]), number(b[1]),
                       number(b[2]), sensors[i].unit);
  }
  out += fmt::format("# T_i_b: triax's frame (b) to Kalibr's accelerometer frame (i), a rotation of {:.3g} deg.\n",
                     rotation_deg(frame));
  out += "imu0:\n  T_i_b:\n";
  for (int r = 0; r < 4; ++r) {
    const auto at = [&](int c) { return r < 3 && c < 3 ? frame(r, c) : (r == c ? 1.0 : 0.0); };
    out += fmt::format("    - [{}, {}, {}, {}]\n", number(at(0)), number(at(1)), number(at(2)), number(at(3)));
  }
  out += fmt::format("  model: scale-misalignment\n  rostopic: {}\n  time_offset: 0.0\n", options.rostopic);
  if (options.update_rate_hz > 0) out += fmt::format("  update_rate: {}\n", number(options.update_rate_hz));
  for (const auto& s : sensors) {
    // The target's A maps d to the frame-i output: its inverse splits into M (and C_gyro_i).
    const Eigen::Matrix3d forward = s.target_A.inverse();
    if (s.sensor == Sensor::accelerometer) {
      // Lower triangular by construction; the upper entries are rounding.
      const Eigen::Matrix3d M = forward.triangularView<Eigen::Lower>();
      out += "  accelerometers:\n    M:\n" + matrix_rows(M, "      ");
    } else {
      const auto lq = lower_times_rotation(forward);
      out += "  gyroscopes:\n    A:\n" + matrix_rows(Eigen::Matrix3d::Zero(), "      ");
      out += "    C_gyro_i:\n" + matrix_rows(lq->Q, "      ");
      out += "    M:\n" + matrix_rows(lq->L, "      ");
    }
  }
  return out;
}

}  // namespace triax::io::detail
