// The one result type every calibration method returns.
//
//   x_hat = A (x_m - b)
//
// x_m is the raw reading in the file's unit, b the offset in that unit, and x_hat the
// calibrated value in the reference's unit (g or m/s^2 for the accelerometer, the field
// unit for the magnetometer, the input unit for the gyroscope bias).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "triax/core/mag_model.hpp"
#include "triax/core/sensor.hpp"

namespace triax {

// How well a fit explains its own data.
// The gyroscope's fit from the turns between still poses (fit/gyro_rotation): the RMS angle
// between the gravity direction each turn predicts and the one measured after it.
struct TurnMisfit {
  double before_rad = 0.0;  // with A = I
  double after_rad = 0.0;   // with the fitted A
};

struct FitStatistics {
  // RMS of 1 - |x_hat| / reference over the samples used, before and after (0 where the
  // sensor has no reference norm: the gyroscope).
  double norm_rms_before = 0.0;
  double norm_rms_after = 0.0;
  std::optional<TurnMisfit> turn_misfit;  // the gyroscope from turns only
  // Six-position only: RMS of x_hat - expected over the static samples, per axis.
  std::optional<Eigen::Vector3d> axis_rms_after;
  int iterations = 0;      // 0 for closed-form methods
  bool converged = true;   // false only for iterative methods that stopped early
  double condition = 0.0;  // condition number of the problem the method solved (0: n/a)
};

// What the magnetometer's trusted calibration (fit/mag_calibrator) reports beside A and b.
struct MagnetometerQuality {
  MagModel model = MagModel::full;
  std::string model_reason;  // why (the request, or the test that chose it)
  RobustLoss loss = RobustLoss::none;
  double loss_scale = 0.0;           // raw units
  std::size_t downweighted = 0;      // by the loss, among those fitted
  std::size_t samples_seen = 0;      // every sample read
  std::size_t thinned = 0;           // dropped from dense regions
  std::size_t screened = 0;          // dropped as outliers (beyond 5 robust sigmas of the start)
  std::size_t samples_fitted = 0;    // what remains
  double residual_sigma = 0.0;       // robust spread of the geometric residual, raw units
  double coverage = 0.0;             // share of the 80 direction cells with samples (planar: of 36 heading sectors)
  int covered_cells = 0;             // cells (planar: sectors) with samples
  std::vector<std::string> missing;  // regions without samples, largest first: "-z (20 cells)", "heading 90-180 deg"
  double heading_error_deg = 0.0;    // worst-case one-sigma heading error it implies
  // The uncertainty: A_std and b_std are honest (a jackknife over time blocks, floored at the
  // white-noise figure); these are the white-noise figures, for comparison.
  std::optional<Eigen::Matrix3d> A_std_white;
  std::optional<Eigen::Vector3d> b_std_white;
  double heading_error_white_deg = 0.0;
  int jackknife_blocks = 0;           // time blocks of the jackknife (0: none, white only)
  double uncertainty_ratio = 1.0;     // largest b_std / b_std_white over the axes
  double residual_correlation = 0.0;  // samples over which the residual stays correlated (1/e)
  double model_error_ratio = 0.0;     // residual spread over the sample-to-sample noise
  std::string uncertainty_reason;     // why the honest figure is what it is, in words
  // Where an accelerometer was recorded beside it (quality/gravity_field_angle): the angle
  // between gravity and the calibrated field over the still samples, and its spread for
  // this calibration and for li's on the same samples, side by side.
  std::size_t angle_samples = 0;  // 0: not checked
  double angle_mean_deg = 0.0;
  double angle_spread_deg = 0.0;
  double angle_spread_li_deg = 0.0;
  std::string angle_accelerometer;  // "as recorded" or "calibrated"
};

struct Calibration {
  Sensor sensor = Sensor::accelerometer;
  std::string method;
  Eigen::Matrix3d A = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  std::optional<Eigen::Matrix3d> A_std;  // standard errors, where the method knows them
  std::optional<Eigen::Vector3d> b_std;

  bool centered = true;    // mean removed before the fit
  double reference = 1.0;  // expected |x_hat|: gravity or field strength
  bool reference_estimated = false;
  std::string unit;                        // unit of x_hat, e.g. "g", "m/s^2", "uT", "input"
  std::string input_unit;                  // unit of x_m, where the input states it (a log: "m/s^2", "gauss")
  std::optional<std::uint32_t> device_id;  // the sensor's id in the log (PX4's device_id)
  std::optional<double> temperature;       // mean deg C of the recording fitted, where it has one
  std::size_t samples = 0;                 // samples the fit used
  std::size_t intervals = 0;               // static intervals the fit used (0: all samples)
  FitStatistics stats;
  std::map<std::string, std::string> options;  // method options, for the record
  std::vector<std::string> warnings;
  std::optional<MagnetometerQuality> magnetometer_quality;  // the trusted magnetometer fit only

  Eigen::Vector3d apply(const Eigen::Vector3d& raw) const { return A * (raw - b); }
};

}  // namespace triax
