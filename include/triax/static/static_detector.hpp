// Finding the still intervals of a recording.
//
// The moving-window variance (summed over the three axes) of the accelerometer (or of
// the gyroscope, without an accelerometer or when asked) is compared with threshold = factor x noise
// variance. The noise variance comes from an initial still period when the recording
// starts with one (its median windowed variance), else from a robust estimate (the
// 10th percentile of the windowed variance over the whole recording, which lies inside
// the still parts whenever at least a tenth of the recording is still). A run is a
// chain of overlapping still windows (still on every detecting sensor); runs are merged
// across short gaps when their mean directions agree, trimmed at both ends
// and kept when they last at least `min_static_s`.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/core/per_sensor.hpp"
#include "triax/io/recording.hpp"

namespace triax {

struct StaticOptions {
  double window_s = 0.5;          // moving-variance window
  double min_static_s = 1.0;      // shortest interval kept
  double threshold_factor = 4.0;  // threshold = factor x noise variance
  double merge_gap_s = 0.3;       // gaps shorter than this are bridged...
  double merge_angle_deg = 2.0;   // ...when the means on both sides agree this well
  double trim_s = 0.2;            // removed from both ends of every interval
  double min_init_s = 2.0;        // shortest initial still period used for the noise level
  // Require a still gyroscope too, where there is an accelerometer. Off by default: in
  // hand-held poses the gyroscope sees tremor far above its noise floor (tens of its
  // noise variance on a real MPU-6050 recording) while gravity's direction holds; the
  // gyroscope alone decides when there is no accelerometer.
  bool use_gyro = false;

  Status validate() const;
};

struct StaticInterval {
  std::size_t begin = 0;                           // first sample
  std::size_t end = 0;                             // one past the last sample
  PerSensor<std::optional<Eigen::Vector3d>> mean;  // per sensor present

  std::size_t size() const { return end - begin; }
};

struct StaticDetection {
  std::vector<StaticInterval> intervals;
  std::size_t window = 0;  // samples
  // Per detecting sensor (accelerometer, gyroscope): noise variance and threshold,
  // in squared file units summed over axes.
  PerSensor<double> noise_variance;
  PerSensor<double> threshold;
  PerSensor<bool> used;
  // The initial still period that set the noise level, if there was one.
  std::optional<std::pair<std::size_t, std::size_t>> initial;
  std::string noise_source;  // "initial still period" or "robust estimate"
};

// Needs the sample rate (timestamps or --rate) and an accelerometer or a gyroscope.
Expected<StaticDetection> detect_static(const io::Recording& recording, const StaticOptions& options);

// The still-interval options a sensor's calibration uses: the gyroscope's own
// calibration also requires a still gyroscope.
StaticOptions still_options_for(Sensor sensor, StaticOptions options);

// Each interval's mean reading of `sensor` (which the recording must hold).
std::vector<Eigen::Vector3d> interval_means(const std::vector<StaticInterval>& intervals, Sensor sensor);

// Mean of `x` over samples [begin, end).
Eigen::Vector3d interval_mean(const Eigen::Matrix3Xd& x, std::size_t begin, std::size_t end);

}  // namespace triax
