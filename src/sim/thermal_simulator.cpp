#include "triax/sim/thermal_simulator.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>

#include "triax/sim/random.hpp"

namespace triax::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Coefficients c1..c_order whose terms reach [0.5, 1] of `drift` at the range's ends.
ThermalCalibration true_polynomial(Random& rng, Sensor sensor, const ThermalSimulationOptions& o, double drift) {
  ThermalCalibration t;
  t.sensor = sensor;
  t.T_ref = 0.5 * (o.T_start + o.T_peak);
  t.T_min = std::min(o.T_start, o.T_peak);
  t.T_max = std::max(o.T_start, o.T_peak);
  t.order = o.order;
  t.constant_is_bias = sensor == Sensor::gyroscope;
  const double half = 0.5 * std::abs(o.T_peak - o.T_start);
  for (auto& c : t.coefficients) {
    c.assign(static_cast<std::size_t>(o.order + 1), 0.0);
    for (int k = 1; k <= o.order; ++k) {
      const double size = drift * rng.uniform(0.5, 1.0) / std::pow(half, k);
      c[static_cast<std::size_t>(k)] = rng.uniform() < 0.5 ? -size : size;
    }
  }
  return t;
}

double temperature_at(const ThermalSimulationOptions& o, double t) {
  const double half = 0.5 * o.duration_s;
  const double full = 1.0 - std::exp(-half / o.tau_s);
  if (t <= half) return o.T_start + (o.T_peak - o.T_start) * (1.0 - std::exp(-t / o.tau_s)) / full;
  return o.T_peak - (o.T_peak - o.T_start) * (1.0 - std::exp(-(t - half) / o.tau_s)) / full;
}

}  // namespace

Status ThermalSimulationOptions::validate() const {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) {
    return invalid_option("ThermalSimulationOptions::rate_hz", fmt::format("{}", rate_hz), "> 0");
  }
  if (!(duration_s > 0) || !std::isfinite(duration_s)) {
    return invalid_option("ThermalSimulationOptions::duration_s", fmt::format("{}", duration_s), "> 0 s");
  }
  if (duration_s * rate_hz > 2e8) return Error{"the simulated recording would have more than 2e8 samples"};
  if (!std::isfinite(T_start) || !std::isfinite(T_peak) || T_start == T_peak) {
    return Error{"thermal simulation: expected two different finite temperatures"};
  }
  if (!(tau_s > 0)) return Error{"thermal simulation: the time constant must be > 0"};
  if (!(accel_noise >= 0) || !(gyro_noise >= 0) || !(temperature_noise >= 0) || !(accel_drift >= 0) ||
      !(gyro_drift >= 0)) {
    return Error{"thermal simulation: noise and drift must be >= 0"};
  }
  if (order < 1 || order > 3) return Error{fmt::format("thermal simulation order {}: expected 1, 2 or 3", order)};
  if (bumps < 0) return Error{"thermal simulation: bumps must be >= 0"};
  if (turn_at_s && !(*turn_at_s > 0 && *turn_at_s < duration_s)) {
    return Error{"thermal simulation: the turn must lie inside the recording"};
  }
  return Ok{};
}

Expected<ThermalSimulation> simulate_thermal(const ThermalSimulationOptions& o) {
  if (auto s = o.validate(); !s) return s.error();
  Random rng(o.seed);
  ThermalSimulation sim;
  // Truth first, in a fixed order.
  sim.accel_truth.sensor = Sensor::accelerometer;
  sim.accel_truth.method = std::string("truth");
  sim.accel_truth.unit = std::string("g");
  sim.accel_truth.reference = 1.0;
  for (int k = 0; k < 3; ++k) sim.accel_truth.b[k] = rng.uniform(-0.05, 0.05);
  sim.gyro_truth.sensor = Sensor::gyroscope;
  sim.gyro_truth.method = std::string("truth");
  sim.gyro_truth.unit = std::string("rad/s");
  for (int k = 0; k < 3; ++k) sim.gyro_truth.b[k] = rng.uniform(-0.02, 0.02);
  sim.accel_thermal = true_polynomial(rng, Sensor::accelerometer, o, o.accel_drift);
  sim.gyro_thermal = true_polynomial(rng, Sensor::gyroscope, o, o.gyro_drift);
  const Eigen::Quaterniond pose = rng.rotation();
  const Eigen::Vector3d turn_axis = rng.unit_vector();
  const Eigen::Vector3d spin = 0.5 * rng.unit_vector();   // rad/s, when moving throughout
  std::vector<std::pair<double, Eigen::Vector3d>> bumps;  // start, axis
  for (int k = 0; k < o.bumps; ++k) bumps.emplace_back(rng.uniform(0.05, 0.95) * o.duration_s, rng.unit_vector());

  const auto n = static_cast<Eigen::Index>(std::floor(o.duration_s * o.rate_hz));
  io::Recording& rec = sim.recording;
  rec.path = std::string("thermal simulation");
  rec.rate_hz = o.rate_hz;
  rec.t_ns.resize(static_cast<std::size_t>(n));
  rec.temperature.resize(static_cast<std::size_t>(n));
  Eigen::Matrix3Xd acc(3, n), gyr(3, n);
  const Eigen::Vector3d up(0, 0, 1.0);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / o.rate_hz;
    rec.t_ns[static_cast<std::size_t>(i)] = std::llround(t * 1e9);
    // Orientation (body to world) and rate (body frame).
    Eigen::Quaterniond q = pose;
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();
    if (o.turn_at_s && t >= *o.turn_at_s) {
      const double a = std::min(1.0, (t - *o.turn_at_s) / 2.0);  // 30 deg over 2 s
      const double angle = kPi / 6 * (1 - std::cos(kPi * a)) / 2;
      q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, turn_axis));
      if (a < 1.0) omega += turn_axis * kPi / 6 * kPi * std::sin(kPi * a) / 4;
    }
    for (const auto& [start, axis] : bumps) {
      if (t < start || t >= start + 2.0) continue;
      const double phase = 2 * kPi * (t - start) / 2.0;
      const double amplitude = 0.2;  // rad
      q = q * Eigen::Quaterniond(Eigen::AngleAxisd(amplitude * std::sin(phase) * std::sin(phase / 2), axis));
      const double d =
          amplitude * (std::cos(phase) * std::sin(phase / 2) * kPi + std::sin(phase) * std::cos(phase / 2) * kPi / 2);
      omega += axis * d;
    }
    if (o.moving) {
      q = q * Eigen::Quaterniond(Eigen::AngleAxisd(spin.norm() * t, spin.normalized()));
      omega += spin;
    }
    const double T_true = temperature_at(o, t);
    rec.temperature[static_cast<std::size_t>(i)] = T_true + o.temperature_noise * rng.normal();
    acc.col(i) = q.toRotationMatrix().transpose() * up + sim.accel_truth.b + sim.accel_thermal.bias_change(T_true) +
                 rng.normal3(o.accel_noise);
    gyr.col(i) = omega + sim.gyro_truth.b + sim.gyro_thermal.bias_change(T_true) + rng.normal3(o.gyro_noise);
  }
  rec.sensors[Sensor::accelerometer] = std::move(acc);
  rec.sensors[Sensor::gyroscope] = std::move(gyr);
  return sim;
}

}  // namespace triax::sim
