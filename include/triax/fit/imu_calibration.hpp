// The whole IMU from one hand-held recording: an initial still period, then N >= 12 still
// poses joined by turns (the protocol of Tedaldi, Pretto and Menegatti, ICRA 2014).
//
//   1. The initial still period (found, or the first --init-static seconds) gives the
//      gyroscope's bias and the noise level the still detector's threshold is a multiple of.
//   2. The threshold sweep (imu_tk's idea): at each multiple, find the still poses and fit
//      the accelerometer to their means; keep the multiple whose fit leaves the smallest
//      residual among those with enough poses.
//   3. The accelerometer: 9 parameters on the pose means (fit/accel_poses).
//   4. The gyroscope: full A in the accelerometer's frame from the turns (fit/gyro_rotation),
//      and from revolutions of a known angle where asked for and found (fit/gyro_known_turns).
//   5. The magnetometer, when present: the trusted ellipsoid fit on all its samples
//      (fit/mag_calibrator), then rotated into the accelerometer's frame by the constant
//      dip (fit/mag_alignment).
// Errors for what cannot be calibrated (no initial still period, too few poses, poses not
// spanning 3-D, a saturated gyroscope); warnings for what weakens the result.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/fit/accel_poses.hpp"
#include "triax/fit/mag_alignment.hpp"
#include "triax/fit/mag_calibrator.hpp"
#include "triax/io/recording.hpp"
#include "triax/static/static_detector.hpp"

namespace triax {

struct ImuOptions {
  double gravity = 1.0;
  std::string accel_unit = "g";
  double init_static_s = 0.0;  // 0: detect the initial still period
  std::vector<double> threshold_factors = {2, 3, 4, 5, 6, 8, 10, 12, 16, 20};
  StaticOptions still;  // window, minimum pose length, merging
  std::size_t min_poses = 12;
  RobustLoss accel_loss = RobustLoss::none;
  MagCalibratorOptions magnetometer;  // its fit.reference is the field (0: estimated)
  // Revolutions of this angle about the vertical inside the poses (Ferraris' protocol), used
  // beside the turns between poses where found (fit/gyro_known_turns): their scale is what a
  // turn about the vertical, which leaves gravity alone, tells the gyroscope.
  std::optional<double> turn_angle_deg;
  double turn_angle_std_deg = 1.0;

  Status validate() const;
};

struct ThresholdTrial {
  double factor = 0;
  std::size_t poses = 0;
  double residual = 0;  // accelerometer: RMS of 1 - |a|/g over the pose means (0: not fitted)
};

struct ImuCalibration {
  Calibration accelerometer, gyroscope;
  std::optional<Calibration> magnetometer;
  std::optional<MagAlignment> alignment;
  std::pair<std::size_t, std::size_t> initial;  // samples [begin, end) of the initial still period
  std::string initial_source;                   // "detected" or "given" (init_static_s)
  double threshold_factor = 0;
  std::vector<ThresholdTrial> sweep;
  std::vector<StaticInterval> poses;
  std::vector<std::string> warnings;
};

// `magnetometer`: the magnetometer's own recording when it was made apart (at its own rate,
// timestamps on the same clock as `recording`, which then has no magnetometer); its samples
// are fitted as they are.
Expected<ImuCalibration> calibrate_imu(const io::Recording& recording, const ImuOptions& options,
                                       const io::Recording* magnetometer = nullptr);

}  // namespace triax
