// Seeded recordings with known truth, for tests, the demo and users' own checks.
//
// Each sensor reads  x_m = A^-1 x + b + noise,  so that the truth satisfies the
// calibration convention x = A (x_m - b). The world frame has z up; at rest the
// accelerometer reads the specific force R^T (0, 0, g) and the magnetometer
// R^T H (cos dip, 0, -sin dip), with R the body-to-world rotation. Rotations are about
// the sensor's own centre (no translational acceleration).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/per_sensor.hpp"

namespace triax::sim {

enum class Scenario {
  six_position,    // the six axis-aligned poses of the paper, random yaw each
  multi_position,  // N random still poses joined by rotations
  tumble,          // smooth random rotation over the sphere, never still
  imu,             // initial still period, then N poses: all three sensors
  // Ferraris' protocol as imucal's example operator ran it: per axis, that axis up (still),
  // a revolution about it in `ferraris_steps` steps with pauses, that axis down (still).
  ferraris,
};
std::string_view to_string(Scenario s);
std::optional<Scenario> scenario_from_string(std::string_view name);

struct SimulationOptions {
  Scenario scenario = Scenario::six_position;
  std::uint64_t seed = 1;
  double rate_hz = 100.0;
  int poses = 0;               // 0: the scenario's default (6, 24, -, 36); ferraris: random poses before it
  double pose_s = 3.0;         // still time per pose
  double move_s = 2.0;         // time of each rotation between poses
  double init_static_s = 0.0;  // still time before the first move (imu: 30 s)
  // six-position: a new random yaw at each pose (the turns between poses sweep wide
  // arcs), or one yaw for all (the shortest turns: six clusters joined by quarter turns).
  bool random_yaw = true;
  double duration_s = 120.0;  // tumble only
  double gravity = 1.0;       // output unit of the accelerometer truth
  double field = 47.95;       // field strength, uT
  double dip_deg = 62.0;
  double accel_noise = 0.002;        // per axis, in gravity units
  double gyro_noise = 0.002;         // rad/s
  double mag_noise = 0.2;            // uT
  double accel_scale = 0.03;         // relative scale errors, uniform in +-
  double accel_misalignment = 0.01;  // rad, uniform in +- per off-diagonal term
  double accel_bias = 0.05;          // gravity units, uniform in +- per axis
  double gyro_scale = 0.0;           // ideal by default: the core calibrates only the bias
  double gyro_misalignment = 0.0;
  double gyro_bias = 0.02;  // rad/s
  double hard_iron = 30.0;  // uT, length of the offset
  double soft_iron = 0.10;  // relative semi-axis deviations, uniform in +-
  PerSensor<bool> sensors{true, true, true};
  // ferraris: the revolutions' sense (+1: counterclockwise seen from above, the gyroscope's
  // axis reading positive), their steps, and how far each ends from its start (standard
  // deviation, degrees: a device brought back by eye against an edge).
  int ferraris_sense = 1;
  int ferraris_steps = 4;
  double ferraris_end_error_deg = 0.0;

  // A clear reason, not a crash, for nonsense values.
  Status validate() const;
};

struct Simulation {
  std::vector<std::int64_t> t_ns;
  PerSensor<std::optional<Eigen::Matrix3Xd>> readings;
  PerSensor<std::optional<Calibration>> truth;
  std::vector<std::pair<std::size_t, std::size_t>> still;  // [begin, end) sample ranges
};

Expected<Simulation> simulate(const SimulationOptions& options);

// The paper's worst case: 150 uT hard iron, +-25 % soft iron.
SimulationOptions worst_case(Scenario scenario, std::uint64_t seed);

}  // namespace triax::sim

#include "triax/io/recording.hpp"

namespace triax::sim {
// The simulated readings as a recording, as if read from `path`.
io::Recording to_recording(const Simulation& sim, const std::string& path = "simulation");
}  // namespace triax::sim
