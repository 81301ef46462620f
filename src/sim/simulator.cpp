#include "triax/sim/simulator.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "triax/sim/random.hpp"

namespace triax::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One piece of the motion: hold `start` (angle 0) or rotate from it by `angle` about
// the body axis `axis` with a smooth-step profile, so the rate is zero at both ends.
struct Segment {
  Eigen::Quaterniond start;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  double angle = 0.0;
  double duration_s = 0.0;
  bool still = true;
};

Segment hold(const Eigen::Quaterniond& q, double duration_s) {
  return {q, Eigen::Vector3d::UnitX(), 0.0, duration_s, true};
}

Segment move(const Eigen::Quaterniond& from, const Eigen::Quaterniond& to, double duration_s) {
  const Eigen::AngleAxisd relative(from.conjugate() * to);
  return {from, relative.axis(), relative.angle(), duration_s, false};
}

// Body-to-world rotation that shows gravity along +`up_in_body`, turned by `yaw`.
Eigen::Quaterniond pose_with_up(const Eigen::Vector3d& up_in_body, double yaw) {
  const Eigen::Quaterniond level = Eigen::Quaterniond::FromTwoVectors(up_in_body, Eigen::Vector3d::UnitZ());
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) * level;
}

std::vector<Segment> plan_motion(const SimulationOptions& o, Random& rng) {
  std::vector<Segment> plan;
  auto add_poses = [&](const std::vector<Eigen::Quaterniond>& poses) {
    for (std::size_t k = 0; k < poses.size(); ++k) {
      if (k > 0) plan.push_back(move(poses[k - 1], poses[k], o.move_s));
      const double still_s = (k == 0 && o.init_static_s > 0) ? o.init_static_s : o.pose_s;
      plan.push_back(hold(poses[k], still_s));
    }
  };
  switch (o.scenario) {
    case Scenario::six_position: {
      const Eigen::Vector3d ups[6] = {Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX(),
                                      -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),  -Eigen::Vector3d::UnitY()};
      std::vector<Eigen::Quaterniond> poses;
      const int n = o.poses > 0 ? o.poses : 6;
      const double yaw = o.random_yaw ? 0.0 : rng.uniform(-kPi, kPi);
      for (int k = 0; k < n; ++k)
        poses.push_back(pose_with_up(ups[k % 6], o.random_yaw ? rng.uniform(-kPi, kPi) : yaw));
      add_poses(poses);
      break;
    }
    case Scenario::multi_position:
    case Scenario::imu: {
      std::vector<Eigen::Quaterniond> poses;
      const int n = o.poses > 0 ? o.poses : (o.scenario == Scenario::imu ? 36 : 24);
      for (int k = 0; k < n; ++k) poses.push_back(rng.rotation());
      add_poses(poses);
      break;
    }
    case Scenario::ferraris: {
      // `poses` random poses first, where asked (a recording with turns of both kinds); then
      // x up, its revolution, x down; then y, then z. Each step turns about the body axis
      // that points up, so gravity stays where it is.
      if (o.poses > 0) {
        std::vector<Eigen::Quaterniond> poses;
        for (int k = 0; k < o.poses; ++k) poses.push_back(rng.rotation());
        add_poses(poses);
      }
      for (int axis = 0; axis < 3; ++axis) {
        const Eigen::Vector3d up = Eigen::Vector3d::Unit(axis);
        Eigen::Quaterniond q = pose_with_up(up, rng.uniform(-kPi, kPi));
        const bool first = plan.empty();
        if (!first) plan.push_back(move(plan.back().start, q, o.move_s));
        plan.push_back(hold(q, first && o.init_static_s > 0 ? o.init_static_s : o.pose_s));
        const double total = o.ferraris_sense * 2 * kPi + rng.normal() * o.ferraris_end_error_deg * kPi / 180;
        for (int step = 0; step < o.ferraris_steps; ++step) {
          const double angle = total / o.ferraris_steps;
          plan.push_back({q, up, angle, o.move_s, false});
          q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, up));
          plan.push_back(hold(q, o.pose_s));
        }
        const Eigen::Quaterniond down = pose_with_up(-up, rng.uniform(-kPi, kPi));
        plan.push_back(move(q, down, o.move_s));
        plan.push_back(hold(down, o.pose_s));
      }
      break;
    }
    case Scenario::tumble: {
      Eigen::Quaterniond q = rng.rotation();
      constexpr double kSegment = 1.5;
      for (double t = 0; t < o.duration_s; t += kSegment) {
        const Eigen::Quaterniond turn(Eigen::AngleAxisd(rng.uniform(kPi / 3, 5 * kPi / 6), rng.unit_vector()));
        const Eigen::Quaterniond next = q * turn;
        plan.push_back(move(q, next, kSegment));
        q = next;
      }
      break;
    }
  }
  return plan;
}

Calibration make_truth(Sensor sensor, const Eigen::Matrix3d& A_inv, const Eigen::Vector3d& b, double reference,
                       std::string unit) {
  Calibration c;
  c.sensor = sensor;
  c.method = "truth";
  c.A = A_inv.inverse();
  c.b = b;
  c.reference = reference;
  c.unit = std::move(unit);
  return c;
}

// diag(1 + u) (I + M): scale errors and small non-orthogonality.
Eigen::Matrix3d scale_and_misalignment(Random& rng, double scale, double misalignment) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      if (r != c) m(r, c) = rng.uniform(-misalignment, misalignment);
    }
  }
  Eigen::Vector3d s;
  for (int k = 0; k < 3; ++k) s[k] = 1.0 + rng.uniform(-scale, scale);
  return s.asDiagonal() * m;
}

}  // namespace

std::string_view to_string(Scenario s) {
  switch (s) {
    case Scenario::six_position:
      return "six-position";
    case Scenario::multi_position:
      return "multi-position";
    case Scenario::tumble:
      return "tumble";
    case Scenario::imu:
      return "imu";
    case Scenario::ferraris:
      return "ferraris";
  }
  return "?";
}

std::optional<Scenario> scenario_from_string(std::string_view name) {
  for (Scenario s :
       {Scenario::six_position, Scenario::multi_position, Scenario::tumble, Scenario::imu, Scenario::ferraris}) {
    if (name == to_string(s)) return s;
  }
  return std::nullopt;
}

Status SimulationOptions::validate() const {
  const SimulationOptions& o = *this;
  auto bad = [](std::string what) { return Status(Error{std::move(what)}); };
  if (!(o.rate_hz > 0 && o.rate_hz <= 1e6)) return bad(fmt::format("rate {} Hz: expected 0 < rate <= 1e6", o.rate_hz));
  if (o.poses < 0 || o.poses > 100000) return bad(fmt::format("poses {}: expected 1..100000 (0: default)", o.poses));
  if (!(o.pose_s > 0) || !(o.move_s > 0)) return bad("pose and move durations must be > 0 s");
  if (!(o.init_static_s >= 0)) return bad("initial still time must be >= 0 s");
  if (!(o.duration_s > 0 && o.duration_s < 1e6)) return bad("tumble duration must be in (0, 1e6) s");
  for (double noise : {o.accel_noise, o.gyro_noise, o.mag_noise}) {
    if (!(noise >= 0 && std::isfinite(noise))) return bad("noise levels must be finite and >= 0");
  }
  if (!(o.gravity > 0) || !(o.field > 0)) return bad("gravity and field must be > 0");
  if (!(o.soft_iron >= 0 && o.soft_iron < 0.9)) return bad("soft iron must be in [0, 0.9)");
  if (!(o.accel_scale >= 0 && o.accel_scale < 0.5) || !(o.gyro_scale >= 0 && o.gyro_scale < 0.5)) {
    return bad("scale errors must be in [0, 0.5)");
  }
  if (!(std::abs(o.accel_misalignment) < 0.2) || !(std::abs(o.gyro_misalignment) < 0.2)) {
    return bad("misalignments must be below 0.2 rad");
  }
  if (!(o.hard_iron >= 0 && std::isfinite(o.hard_iron))) return bad("hard iron must be finite and >= 0");
  if (o.ferraris_sense != 1 && o.ferraris_sense != -1) return bad("the revolutions' sense must be +1 or -1");
  if (o.ferraris_steps < 1 || o.ferraris_steps > 36) return bad("a revolution takes 1 to 36 steps");
  if (!(o.ferraris_end_error_deg >= 0 && o.ferraris_end_error_deg < 45)) {
    return bad("a revolution's end error must be in [0, 45) degrees");
  }
  return Ok{};
}

SimulationOptions worst_case(Scenario scenario, std::uint64_t seed) {
  SimulationOptions o;
  o.scenario = scenario;
  o.seed = seed;
  o.hard_iron = 150.0;
  o.soft_iron = 0.25;
  return o;
}

Expected<Simulation> simulate(const SimulationOptions& o) {
  if (auto s = o.validate(); !s) return s.error();
  Random rng(o.seed);
  // Truth first, in a fixed order, so a seed means the same sensors whatever the motion.
  const Eigen::Matrix3d acc_inv = scale_and_misalignment(rng, o.accel_scale, o.accel_misalignment);
  Eigen::Vector3d acc_b;
  for (int k = 0; k < 3; ++k) acc_b[k] = o.gravity * rng.uniform(-o.accel_bias, o.accel_bias);
  const Eigen::Matrix3d gyr_inv = scale_and_misalignment(rng, o.gyro_scale, o.gyro_misalignment);
  Eigen::Vector3d gyr_b;
  for (int k = 0; k < 3; ++k) gyr_b[k] = rng.uniform(-o.gyro_bias, o.gyro_bias);
  const Eigen::Matrix3d q_soft = rng.rotation().toRotationMatrix();
  Eigen::Vector3d soft;
  for (int k = 0; k < 3; ++k) soft[k] = 1.0 + rng.uniform(-o.soft_iron, o.soft_iron);
  const Eigen::Matrix3d mag_inv = q_soft * soft.asDiagonal() * q_soft.transpose();
  const Eigen::Vector3d mag_b = o.hard_iron * rng.unit_vector();

  const std::vector<Segment> plan = plan_motion(o, rng);
  double total_s = 0;
  for (const auto& s : plan) total_s += s.duration_s;
  const auto n = static_cast<Eigen::Index>(std::floor(total_s * o.rate_hz));
  if (n < 2) return Error{"the simulated recording would have fewer than 2 samples"};
  if (n > 200'000'000) return Error{fmt::format("the simulated recording would have {} samples; at most 2e8", n)};

  Simulation sim;
  sim.t_ns.resize(static_cast<std::size_t>(n));
  Eigen::Matrix3Xd acc(3, n), gyr(3, n), mag(3, n);
  const double dip = o.dip_deg * kPi / 180.0;
  const Eigen::Vector3d field_world(o.field * std::cos(dip), 0.0, -o.field * std::sin(dip));
  const Eigen::Vector3d up(0, 0, o.gravity);

  std::size_t seg = 0;
  double seg_start = 0;
  std::size_t still_begin = 0;
  bool in_still = false;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / o.rate_hz;
    while (seg + 1 < plan.size() && t >= seg_start + plan[seg].duration_s) {
      seg_start += plan[seg].duration_s;
      ++seg;
    }
    const Segment& s = plan[seg];
    const double tau = std::clamp((t - seg_start) / s.duration_s, 0.0, 1.0);
    const double progress = tau * tau * (3 - 2 * tau);
    const double rate = 6 * tau * (1 - tau) / s.duration_s;
    const Eigen::Quaterniond q = s.start * Eigen::Quaterniond(Eigen::AngleAxisd(s.angle * progress, s.axis));
    const Eigen::Matrix3d R = q.toRotationMatrix();
    const Eigen::Vector3d omega = s.axis * (s.angle * rate);

    sim.t_ns[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(std::llround(t * 1e9));
    acc.col(i) = acc_inv * (R.transpose() * up) + acc_b + rng.normal3(o.accel_noise * o.gravity);
    gyr.col(i) = gyr_inv * omega + gyr_b + rng.normal3(o.gyro_noise);
    mag.col(i) = mag_inv * (R.transpose() * field_world) + mag_b + rng.normal3(o.mag_noise);

    if (s.still && !in_still) {
      still_begin = static_cast<std::size_t>(i);
      in_still = true;
    } else if (!s.still && in_still) {
      sim.still.emplace_back(still_begin, static_cast<std::size_t>(i));
      in_still = false;
    }
  }
  if (in_still) sim.still.emplace_back(still_begin, static_cast<std::size_t>(n));

  const std::string acc_unit =
      o.gravity == 1.0 ? "g" : (std::abs(o.gravity - 9.80665) < 1e-9 ? "m/s^2" : "gravity units");
  if (o.sensors[Sensor::accelerometer]) {
    sim.readings[Sensor::accelerometer] = std::move(acc);
    sim.truth[Sensor::accelerometer] = make_truth(Sensor::accelerometer, acc_inv, acc_b, o.gravity, acc_unit);
  }
  if (o.sensors[Sensor::gyroscope]) {
    sim.readings[Sensor::gyroscope] = std::move(gyr);
    sim.truth[Sensor::gyroscope] = make_truth(Sensor::gyroscope, gyr_inv, gyr_b, 0.0, "rad/s");
  }
  if (o.sensors[Sensor::magnetometer]) {
    sim.readings[Sensor::magnetometer] = std::move(mag);
    sim.truth[Sensor::magnetometer] = make_truth(Sensor::magnetometer, mag_inv, mag_b, o.field, "uT");
  }
  return sim;
}

}  // namespace triax::sim

namespace triax::sim {

io::Recording to_recording(const Simulation& sim, const std::string& path) {
  io::Recording rec;
  rec.path = path;
  rec.t_ns = sim.t_ns;
  rec.sensors = sim.readings;
  if (sim.t_ns.size() >= 2) rec.rate_hz = 1e9 / static_cast<double>(sim.t_ns[1] - sim.t_ns[0]);
  return rec;
}

}  // namespace triax::sim
