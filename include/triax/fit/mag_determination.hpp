// When a magnetometer recording that is still growing has said enough (triax live): the
// latest fit of MagCalibrator::finish calibrates (its model is determined, within the
// bounds), covers the sphere beyond a share, predicts a heading error within its limit, and
// has stopped moving: its offset agrees, within what the noise explains, with the offset
// fitted on at most the first `settle_share` of the same samples, with the same model.
// (Against the fit just before it, the test would depend on how often one refits: a fit a
// second earlier, on 1 % fewer samples, always agrees.) Until then, what is lacking, in
// words, and where to turn next.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/quality/coverage.hpp"

namespace triax {

struct DeterminationLimits {
  // Share of the sphere at least: above the calibrator's warning (0.5), which one hemisphere
  // passes (its edge cells count: 59 %), leaving the model extrapolated over the other half.
  // Whole recordings of real sensors cover 86-100 %.
  double coverage = 0.75;
  double heading_error_deg = 1.0;  // predicted, worst case, one sigma, at most
  // The accelerometer (fit/accel_determination): the predicted tilt error, worst case over
  // the six faces, one sigma, at most.
  // 0.1 deg: the whole Xsens MTi recording of 38 poses predicts 0.061 deg; the MPU-6050's 10
  // poses 2.8 deg.
  double tilt_error_deg = 0.1;
  // The IMU (fit/imu_determination): the gyroscope's predicted rate error, worst case over
  // rotations about its three axes, one sigma, relative, at most. 0.5 %: the whole Xsens MTi
  // recording (37 turns) predicts 0.22 %.
  double rate_error = 0.005;
  // The fit on n of the N samples differs from the fit on all N by sigma sqrt(N/n - 1) on
  // white noise (nested least squares; sigma the standard error on N), by
  // sqrt(sigma_n^2 - sigma_N^2) in general (poses; see settle_lacking): the offset's move,
  // over that, at most this on every axis. The standard errors are the jackknife's, which
  // include the drift of a real sensor.
  double settle_ratio = 3.5;
  double settle_share = 0.75;  // the earlier fit is on at most this share of the samples

  Status validate() const;
};

struct Determination {
  bool determined = false;
  std::vector<Error> lacking;  // what keeps it from being determined, in words
  std::string advice;          // where to turn next (empty when the sphere is covered)
};

// The fits of a growing recording, each with the samples it saw, for the fit on the first
// `share` of a later one's samples; only those a later judgement can still need are kept.
class FitHistory {
 public:
  struct Entry {
    std::size_t samples;
    Calibration fit;
  };
  explicit FitHistory(double share) : share_(share) {}
  void add(std::size_t samples, const Calibration& fit);
  // The latest fit on at most share x `samples` samples, if any (`samples` never decreasing).
  const Entry* earlier(std::size_t samples) const;

 private:
  double share_;
  std::vector<Entry> fits_;  // by samples, increasing
};

// What keeps `fit` (on `count` units: samples, or poses) from having settled: against the
// latest fit in `history` on at most settle_share of them, `model_of` the same and the offset's
// move within settle_ratio of what the noise explains. Empty when it has settled.
// `units_unequal` (poses: the first ones, before every face was up, tell less than the later):
// the spread is sqrt(sigma_n^2 - sigma_N^2) from the earlier fit's own errors where that is
// larger. Not for samples: on the magnetometer's real recordings the jackknife's errors of an
// early fit, larger than white, let it through too soon (QMC5883L filtered: determined at 9058
// samples, 4.5 standard errors from the whole recording's offset; 2.9 without).
std::string settle_lacking(const Calibration& fit, std::size_t count, const FitHistory& history,
                           const DeterminationLimits& limits, const char* units,
                           std::string (*model_of)(const Calibration&), bool units_unequal);

// `fit`: MagCalibrator::finish on `samples` samples; `coverage`: the directions seen
// (MagCalibrator::running_coverage); `history`: the fits before it.
Determination judge_determination(const Expected<Calibration>& fit, std::size_t samples, const FitHistory& history,
                                  const Coverage& coverage, const DeterminationLimits& limits);

}  // namespace triax
