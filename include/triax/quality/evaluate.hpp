// The paper's figures for a calibration on a recording, before and after:
//  - accelerometer: over the still samples, per-axis and overall RMS of calibrated
//    minus expected (+-g on the nearest axis) when the poses are the six axis-aligned
//    ones, and always the RMS of 1 - |a| / g;
//  - magnetometer: RMS of 1 - |h| / H over all samples;
//  - gyroscope: RMS of the calibrated still samples (what is left of the bias).
// "Overall" is the RMS of the error vector's length, as in the paper's Table 1.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/recording.hpp"
#include "triax/static/static_detector.hpp"

namespace triax {

struct Figures {
  std::optional<Eigen::Vector3d> axis_rms;              // six-position only
  std::optional<double> overall_rms;                    // |axis_rms|
  double norm_rms = 0.0;                                // 1 - |x| / reference (accelerometer, magnetometer)
  Eigen::Vector3d still_rms = Eigen::Vector3d::Zero();  // gyroscope
};

// The figures of `cal` on `samples`; `expected` (the six-position readings) adds the per-axis RMS.
Figures figures_of(const Calibration& cal, const Eigen::Matrix3Xd& samples, const Eigen::Matrix3Xd* expected);

// Drift with temperature: the RMS, per axis, of the one-minute means of the still samples about
// their still interval's mean, without and with the thermal correction (both through A and b
// where the file has them), over the recording's temperatures.
struct ThermalDrift {
  double T_min = 0.0, T_max = 0.0;
  std::size_t minutes = 0;  // one-minute means
  Eigen::Vector3d before = Eigen::Vector3d::Zero();
  Eigen::Vector3d after = Eigen::Vector3d::Zero();
};

struct SensorEvaluation {
  Sensor sensor;
  std::size_t samples = 0;
  double reference = 0.0;
  bool six_position = false;
  bool thermal_only = false;  // the file has only a thermal calibration: just the drift
  Figures before;             // raw readings taken as calibrated (A = I, b = 0)
  Figures after;
  std::optional<ThermalDrift> drift;  // where the file has a thermal calibration and the recording temperatures
};

// Figures of `cal` on the samples of one sensor; `still` is needed for the
// accelerometer and gyroscope (their still intervals), ignored for the magnetometer.
// `corrected`, where given, is the sensor's readings corrected for temperature: "after" is
// `cal` on them.
SensorEvaluation evaluate_sensor(const io::Recording& rec, const Calibration& cal,
                                 const std::vector<StaticInterval>& still, const Eigen::Matrix3Xd* corrected = nullptr);

struct Evaluation {
  std::vector<SensorEvaluation> sensors;
  std::optional<StaticDetection> detection;
};

// Every sensor present in both the recording and the file (a thermal calibration applied where
// the recording has temperatures).
Expected<Evaluation> evaluate(const io::Recording& rec, const io::CalibrationFile& file, const StaticOptions& still);

}  // namespace triax
