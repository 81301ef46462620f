// A still IMU warming up and cooling down, with biases polynomial in temperature: the
// known truth of the thermal calibration's tests and of `triax simulate thermal`.
//
// The temperature rises from T_start to T_peak over the first half (a first-order approach,
// time constant tau) and falls back over the second. Each sensor reads
//   x_m = x + b + bias_change(T) + noise,  bias_change(T) = sum_k=1..order c_k (T - T_ref)^k,
// (A = I: the thermal fit sees the raw sum), x the specific force of gravity (accelerometer, g) or
// the rotation rate (gyroscope, rad/s: zero while still) in
// one random orientation. Bumps (short wobbles that come back to the same orientation), a turn
// to another orientation, or turning throughout are there to be found and refused.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/thermal.hpp"
#include "triax/io/recording.hpp"

namespace triax::sim {

struct ThermalSimulationOptions {
  std::uint64_t seed = 1;
  double rate_hz = 100.0;
  double duration_s = 3600.0;
  double T_start = 15.0;  // deg C
  double T_peak = 65.0;
  double tau_s = 600.0;
  double accel_noise = 0.002;       // per sample, g
  double gyro_noise = 0.002;        // rad/s
  double temperature_noise = 0.01;  // deg C, of the temperature sensor
  // Largest |c_k| (T - T_ref)^k at the range's ends, per term: each drawn in [0.5, 1] of it with a
  // random sign, so that every term of the cubic matters.
  double accel_drift = 0.006;       // g
  double gyro_drift = 0.002;        // rad/s
  int order = 3;                    // of the true polynomials
  int bumps = 0;                    // wobbles of 2 s, back to the same orientation
  std::optional<double> turn_at_s;  // a turn of 30 deg, kept, at this time
  bool moving = false;              // turning throughout

  Status validate() const;
};

struct ThermalSimulation {
  io::Recording recording;                         // t, accelerometer, gyroscope, temperature
  Calibration accel_truth, gyro_truth;             // A and b
  ThermalCalibration accel_thermal, gyro_thermal;  // the true polynomials (c0 = 0)
};

Expected<ThermalSimulation> simulate_thermal(const ThermalSimulationOptions& options);

}  // namespace triax::sim
