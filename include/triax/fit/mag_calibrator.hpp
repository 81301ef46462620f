// The magnetometer calibration users can trust, fed one block of samples at a time.
//
// Memory stays bounded whatever the length of the recording: the li fit's 35 power sums
// over every sample, plus the samples themselves until they reach 80 x `per_cell`; from
// then on each of the 80 direction cells of the running li fit keeps at most `per_cell`
// (those whose hashed index is smallest: a uniform choice, the same in every run). At
// any moment it reports the samples seen, the cells covered and a running li fit;
// `finish` then does the whole job, on the kept samples thinned again to `per_cell` in
// the cells of the final start, so that one slow pose does not dominate the fit:
//   1. the start: li (a sphere fit where li cannot: a hard-iron model on few directions),
//      refitted without the samples beyond 5 robust sigmas (spikes, a passing motor);
//   2. the geometric (maximum-likelihood) refinement with a robust loss, for the model
//      asked for, or for `auto` the simplest of hard, diagonal, full that the data
//      supports (a likelihood-ratio test of the larger model's improvement);
//   3. refusal when the samples cannot determine the model, or the fit breaks the
//      sanity bounds; a warning when the coverage is low;
//   4. standard errors, coverage with its missing regions, the predicted heading error.
//      The standard errors are honest on real sensors: a delete-a-block jackknife over
//      contiguous stretches of the recording (fit/sandwich_covariance.hpp), floored at the
//      white-noise figure, which is reported beside them with the reason they differ.
// With `planar` the kept samples go to fit/mag_planar instead (turns about one axis).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/samples.hpp"
#include "triax/fit/mag_bounds.hpp"
#include "triax/fit/mag_ml.hpp"
#include "triax/fit/method.hpp"
#include "triax/fit/quadric_scatter.hpp"
#include "triax/model/sphere_grid.hpp"
#include "triax/quality/coverage.hpp"

namespace triax {

struct MagCalibratorOptions {
  FitOptions fit;                 // field (reference; 0: estimated), unit, centring of li
  std::optional<MagModel> model;  // empty: auto
  // Turns about one axis only: calibrate the horizontal field (fit/mag_planar); never
  // chosen by auto, which refuses such samples and points here.
  bool planar = false;
  RobustLoss loss = RobustLoss::huber;
  double loss_scale = 0.0;  // raw units; 0: from the noise (3 robust sigmas)
  std::size_t per_cell = 250;
  double coverage_warning = 0.5;  // warn below this share of the sphere
  MagBounds bounds;
  // Significance of the likelihood-ratio test that picks the model for auto.
  double model_test_level = 1e-3;
  // Contiguous time blocks of the jackknife behind the standard errors (fewer when the
  // recording is short: each keeps at least 100 samples); 0: white-noise errors only.
  int jackknife_blocks = 20;

  Status validate() const;
};

// Sets `o`'s model from its name: auto, hard, diagonal, full or planar; false for another.
bool set_mag_model(MagCalibratorOptions& o, std::string_view name);

class MagCalibrator {
 public:
  explicit MagCalibrator(MagCalibratorOptions options = {});

  void add(const Samples& block);
  std::size_t seen() const { return scatter_.count(); }
  std::size_t kept() const { return kept_.size(); }
  // li's power sums over every sample added (what a li fit of the whole recording needs).
  const QuadricScatter& scatter() const { return scatter_; }
  // Cells holding samples, as the running fit sees their directions (0 before it exists).
  int covered_cells() const;
  // The same cells with their empty regions named (all empty before the running fit exists).
  Coverage running_coverage() const;
  // The kept samples' directions under `cal` (a whole fit's view of the sphere).
  Coverage coverage_under(const Calibration& cal) const;
  // li on every sample so far.
  Expected<Calibration> running_fit() const;
  // The whole fit on what has been added so far; may be called at any moment (the
  // stream goes on unchanged).
  Expected<Calibration> finish() const;

 private:
  struct Kept {
    Eigen::Vector3d h;
    std::uint64_t index;  // in the recording, from 0
    std::uint64_t priority;
    int cell;
  };
  void refit();
  void place(std::size_t index);
  void rebuild_cells(const Calibration& cal, bool cells_known = false);
  void sort_kept_by_priority();
  void update_largest_top();
  Eigen::Matrix3Xd kept_samples() const;
  Expected<Calibration> finish_planar(const Eigen::Matrix3Xd& all) const;
  // finish's steps (fit/mag_calibrator.cpp): samples that cannot be an ellipsoid refused;
  // the samples fitted; the calibration of the chosen fit, with its checks and its quality.
  struct Fitted;
  Status check_ellipsoid(const Eigen::Matrix3Xd& all) const;
  Fitted fitted_samples(Calibration& start) const;
  Expected<Calibration> calibration_of(MlFit& fit, const std::string& reason, const Eigen::Matrix3Xd& all,
                                       const Fitted& fitted) const;
  // Each sample's time block (index in the recording * G / seen), for the jackknife; empty
  // when the recording is too short for two blocks of 100 samples.
  std::vector<int> time_blocks(const std::vector<std::uint64_t>& index) const;

  MagCalibratorOptions options_;
  Status valid_;  // options_.validate(): while an error, add keeps nothing and finish returns it
  QuadricScatter scatter_;
  std::vector<Kept> kept_;
  // The samples' smallest and largest norm: all alike, they are directions, not a field.
  double norm2_min_ = INFINITY;  // of |h|^2
  double norm2_max_ = 0.0;
  // Neighbouring samples' differences, for the noise between them: the samples of a sensor
  // never turned spread no more than that.
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
  double difference_squares_ = 0.0;
  // Per cell, its kept samples (their priorities beside their places in kept_, so that the
  // heap's comparisons read no sample) as a max-heap on priority: the top goes first.
  struct CellEntry {
    std::uint64_t priority;
    std::size_t index;
  };
  struct ByPriority {
    bool operator()(const CellEntry& a, const CellEntry& b) const { return a.priority < b.priority; }
  };
  std::array<std::vector<CellEntry>, model::SphereGrid::kCells> cells_;
  std::array<bool, model::SphereGrid::kCells> seen_cells_{};  // by the running fit
  // The cells holding per_cell samples; when all are, the largest of their largest
  // priorities: a sample at or above it is dropped in any cell, so its cell need not be found.
  int full_cells_ = 0;
  std::uint64_t largest_top_ = 0;
  std::optional<Calibration> running_;
  std::size_t next_refit_ = 2000;
  bool thinning_ = false;  // the kept samples reached the capacity once
};

}  // namespace triax
