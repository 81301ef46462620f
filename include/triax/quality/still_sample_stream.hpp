// find_still_samples for a recording that arrives block by block, without holding it: what
// the check of the angle between gravity and the field keeps of a 10^6-row recording is the
// samples near the median norm, not all 48 MB of both sensors (on a virtual machine each
// fresh megabyte costs more in page faults than the parse that fills it).
//
// Gravity's norm is taken at every sample; both vectors are kept only where it lies in a
// window about the median of the first rows (an eighth), `margin` wider on each side than the still
// samples' tolerance. The still samples (within the tolerance of the whole recording's
// median) all fall in it unless the motion changes its character during the recording; the
// median itself is found among the kept samples from the counts below and above the window.
// finish() then gives exactly what find_still_samples gives on the whole recording, or says
// it cannot (the caller reads the recording whole).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>

#include "triax/core/calibration.hpp"
#include "triax/core/samples.hpp"
#include "triax/core/unset_allocator.hpp"
#include "triax/quality/gravity_field_angle.hpp"

namespace triax {

class StillSampleStream {
 public:
  // `accel`, when given, calibrates the accelerometer as find_still_samples' does.
  explicit StillSampleStream(const Calibration* accel = nullptr, double still_tolerance = 0.02, double margin = 0.01);

  // The next rows: the accelerometer's and the magnetometer's samples at the same instants
  // (blocks of different lengths are none: from then on finish gives nothing).
  // `expected_rows`: the whole recording's, as far as the reader can tell (0: unknown), so
  // the kept samples are stored once, not moved as they grow.
  void add(const Samples& acc, const Samples& mag, std::size_t expected_rows = 0);

  // The still samples, their columns in accelerometer() and magnetometer(), as
  // find_still_samples gives them on the whole recording (the same norms, bit for bit); none
  // when the recording was empty, when some of them fell outside the window, or when the two
  // sensors' blocks differed in length.
  std::optional<StillSamples> finish() const;

  Eigen::Map<const Eigen::Matrix3Xd> accelerometer() const;  // the kept samples
  Eigen::Map<const Eigen::Matrix3Xd> magnetometer() const;
  std::size_t seen() const { return seen_; }
  std::size_t kept() const { return norm_.size(); }

 private:
  // Places the window by the norms held so far (norm_), keeps those inside it at the front
  // of the buffers and returns how many.
  std::size_t open_window();

  StillSamples search_;  // the accelerometer's calibration and the tolerance
  double margin_;
  bool window_open_ = false;  // before: every sample kept
  bool mismatched_ = false;
  double low_ = 0, high_ = 0;
  std::size_t below_ = 0, above_ = 0;  // samples outside [low_, high_], NaN above
  std::size_t seen_ = 0;
  std::size_t expected_rows_ = 0;
  UnsetVector<double> acc_, mag_, norm_;
};

}  // namespace triax
