// A sensor's bias against temperature: per axis a polynomial in (T - T_ref),
//
//   bias(T) = c0 + c1 (T - T_ref) + c2 (T - T_ref)^2 + ...,
//
// in the sensor's input unit, with T clamped to the range the fit saw [T_min, T_max] (as
// ArduPilot's INS_TCAL and PX4's TC_* do: a polynomial is not to be trusted beyond its data).
// The correction is applied to the raw reading before the static calibration:
//
//   x_hat = A (x_m - [bias(T) - bias(T_cal)] - b)
//
// where T_cal is the temperature of the recording A and b were fitted on (T_ref when not
// known). Without a static calibration for the sensor, a gyroscope's whole bias(T) is
// removed; an accelerometer's or a magnetometer's c0 holds gravity or the field of the one
// orientation it was recorded in, so only bias(T) - c0 is.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "triax/core/sensor.hpp"

namespace triax {

struct ThermalCalibration {
  Sensor sensor = Sensor::gyroscope;
  double T_ref = 0.0;  // deg C
  double T_min = 0.0;  // the range of the still samples fitted
  double T_max = 0.0;
  int order = 1;
  std::string order_reason;  // the request, or the test that chose it
  // Per axis, c0..c_order (input units per deg C^k), their standard errors and covariance.
  std::array<std::vector<double>, 3> coefficients;
  std::array<std::vector<double>, 3> coefficients_std;
  std::array<Eigen::MatrixXd, 3> covariance;
  // false: c0 holds gravity or the field in the recording's one orientation, not a bias.
  bool constant_is_bias = true;
  std::string unit;                                        // the input unit, where known
  std::optional<std::uint32_t> device_id;                  // the sensor's id in the log (PX4's TC_*_ID)
  Eigen::Vector3d residual_rms = Eigen::Vector3d::Zero();  // of the bins' means about the fit, input units
  double noise_inflation = 1.0;                            // the errors' factor over white noise (model error, drift)
  // Warm-up against cool-down: the largest |bias_warm(T) - bias_cool(T)| per axis over the range
  // both cover, where the recording has both.
  std::optional<Eigen::Vector3d> hysteresis;
  std::optional<Eigen::Vector3d> hysteresis_std;
  std::size_t samples = 0;   // still samples fitted
  std::size_t left_out = 0;  // samples left out as moving
  std::vector<std::string> warnings;

  double clamp(double T) const;
  // sum_k>=1 c_k (clamp(T) - T_ref)^k: the bias's change from its value at T_ref.
  Eigen::Vector3d bias_change(double T) const;
  // Its standard error, from the coefficients' covariance.
  Eigen::Vector3d bias_change_std(double T) const;
  // c0 + bias_change(T).
  Eigen::Vector3d bias(double T) const;
  // What to subtract from a raw reading at temperature T (see the top of this file):
  // bias(T) - bias(T_cal) where a static calibration at T_cal follows, else bias(T) for a
  // gyroscope and bias_change(T) for the others.
  Eigen::Vector3d correction(double T, bool static_follows, std::optional<double> T_cal) const;
};

}  // namespace triax
