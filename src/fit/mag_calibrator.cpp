#include "triax/fit/mag_calibrator.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <future>

#include "option_checks.hpp"
#include "robust_sigma.hpp"
#include "triax/core/splitmix.hpp"
#include "triax/core/two_halves.hpp"
#include "triax/fit/ellipsoid_li.hpp"
#include "triax/fit/mag_planar.hpp"
#include "triax/noise/noise_fit.hpp"
#include "triax/quality/heading_error.hpp"
#include "triax/quality/residuals.hpp"

namespace triax {
namespace {

// The sample's place in the uniform choice of each cell: a hash of its index.
std::uint64_t priority_of(std::uint64_t index) { return splitmix64(index); }

std::size_t capacity(const MagCalibratorOptions& o) { return o.per_cell * model::SphereGrid::kCells; }

// |h - b| (1 - H / |A (h - b)|) for each sample.
Eigen::VectorXd geometric_residuals(const Eigen::Matrix3Xd& x, const Calibration& cal) {
  Eigen::VectorXd r(x.cols());
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const Eigen::Vector3d d = x.col(i) - cal.b;
    r[i] = d.norm() * (1 - cal.reference / (cal.A * d).norm());
  }
  return r;
}

// The samples within 5 robust sigmas of the calibration's ellipsoid, as their columns.
std::vector<Eigen::Index> inliers(const Eigen::Matrix3Xd& x, const Calibration& cal) {
  const Eigen::VectorXd r = geometric_residuals(x, cal);
  const double limit = 5 * detail::robust_sigma(r);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    if (std::abs(r[i]) <= limit) keep.push_back(i);
  }
  return keep;
}

// How the residuals behave in time, from the pairs of fitted samples `lag` apart in the
// recording: the first lag (1, 2, 4, ...) whose correlation falls below 1/e, and the
// residuals' spread over the sample-to-sample noise (from neighbours' differences). White
// residuals give 1 and 1; a model error gives a slow wander, many samples long and larger
// than the noise. Zeros where too few neighbours were kept (thinned recordings).
std::pair<double, double> residual_texture(const Eigen::VectorXd& r, const std::vector<std::uint64_t>& index) {
  std::vector<std::size_t> order(index.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return index[a] < index[b]; });
  const double mean = r.mean();
  const auto correlation = [&](std::uint64_t lag, std::vector<double>* differences) {
    double sxy = 0, sxx = 0, syy = 0;
    std::size_t pairs = 0;
    for (std::size_t i = 0, j = 0; i < order.size(); ++i) {
      while (j < order.size() && index[order[j]] < index[order[i]] + lag) ++j;
      if (j == order.size()) break;
      if (index[order[j]] != index[order[i]] + lag) continue;
      const double a = r[static_cast<Eigen::Index>(order[i])] - mean, b = r[static_cast<Eigen::Index>(order[j])] - mean;
      sxy += a * b, sxx += a * a, syy += b * b;
      if (differences) differences->push_back(b - a);
      ++pairs;
    }
    return pairs >= 50 && sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : NAN;
  };
  std::vector<double> differences;
  if (std::isnan(correlation(1, &differences))) return {0.0, 0.0};
  const double noise = detail::robust_sigma(differences) / std::sqrt(2.0);
  const double ratio = noise > 0 ? detail::robust_sigma(r) / noise : 0.0;
  double length = 0;
  for (std::uint64_t lag = 1; lag <= index.size() / 4; lag *= 2) {
    const double c = correlation(lag, nullptr);
    if (std::isnan(c)) break;
    length = static_cast<double>(lag);
    if (c < std::exp(-1.0)) break;
  }
  return {length, ratio};
}

// |h|^2 = 2 c.h + k by least squares: an offset-only start where li has too few
// directions.
Expected<Calibration> sphere_start(const Eigen::Matrix3Xd& x, const FitOptions& options) {
  const Eigen::Vector3d mean = x.rowwise().mean();
  Eigen::MatrixXd D(x.cols(), 4);
  Eigen::VectorXd y(x.cols());
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const Eigen::Vector3d u = x.col(i) - mean;
    D.row(i) << 2 * u.transpose(), 1.0;
    y[i] = u.squaredNorm();
  }
  const Eigen::Vector4d s = D.colPivHouseholderQr().solve(y);
  const Eigen::Vector3d c = s.head<3>();
  const double R2 = s[3] + c.squaredNorm();
  if (!s.allFinite() || !(R2 > 0)) return Error{"no sphere fits the samples"};
  const double R = std::sqrt(R2);
  Calibration cal =
      new_calibration(Sensor::magnetometer, "sphere", options, options.reference > 0 ? options.reference : R);
  cal.b = mean + c;
  cal.A = (cal.reference / R) * Eigen::Matrix3d::Identity();
  return cal;
}

// The honest and the white-noise figures side by side, and why they differ.
void describe_uncertainty(const MlFit& fit, const Eigen::VectorXd& residuals, const std::vector<std::uint64_t>& index,
                          MagnetometerQuality& q) {
  const Calibration& cal = fit.calibration;
  Eigen::Matrix3d A_white;
  for (int k = 0; k < 9; ++k) A_white(k / 3, k % 3) = std::sqrt(std::max(0.0, fit.covariance_white(k, k)));
  q.A_std_white = A_white;
  q.b_std_white = fit.covariance_white.diagonal().tail<3>().cwiseMax(0.0).cwiseSqrt();
  q.heading_error_white_deg = predict_heading_error(cal, fit.covariance_white).deg;
  q.jackknife_blocks = fit.jackknife_blocks;
  q.uncertainty_ratio = cal.b_std->cwiseQuotient(q.b_std_white->cwiseMax(1e-300)).maxCoeff();
  const auto [length, ratio] = residual_texture(residuals, index);
  q.residual_correlation = length;
  q.model_error_ratio = ratio;
  if (fit.jackknife_blocks == 0) {
    q.uncertainty_reason =
        "white-noise errors only (too short a recording for a jackknife over time): they hold if the residuals are "
        "independent";
    return;
  }
  const std::string texture = length > 0
                                  ? fmt::format(
                                        "; the residuals stay correlated over {:g} sample{} and spread {:.1f}x the "
                                        "sample-to-sample noise",
                                        length, length == 1 ? "" : "s", ratio)
                                  : "";
  // A jackknife of G blocks has G - 1 degrees of freedom: by chance alone its variance
  // exceeds the white one's by up to chi^2_0.999(G - 1) / (G - 1).
  const double dof = fit.jackknife_blocks - 1.0;
  const double chance = std::sqrt(chi_square_quantile(0.999, dof) / dof);
  if (q.uncertainty_ratio <= chance) {
    q.uncertainty_reason = fmt::format(
        "the jackknife over {} time blocks agrees with the white-noise errors (up to {:.2f}x, within the {:.2f}x that "
        "chance gives {} blocks){}",
        fit.jackknife_blocks, q.uncertainty_ratio, chance, fit.jackknife_blocks, texture);
  } else {
    q.uncertainty_reason = fmt::format(
        "the jackknife over {} time blocks gives offset errors up to {:.1f}x the white-noise figure: the fit moves "
        "between stretches of the recording more than the noise explains, an error the model lacks (iron nearby, a "
        "field not uniform over the path, non-linearity){}",
        fit.jackknife_blocks, q.uncertainty_ratio, texture);
  }
}

struct ModelChoice {
  std::size_t chosen;  // in `fits`
  std::string reason;
};

// For auto, the simplest determined model that no larger determined model beats
// significantly (a likelihood-ratio test at options.model_test_level); else the one asked for.
Expected<ModelChoice> choose_model(const std::vector<MlFit>& fits, const MagCalibratorOptions& options,
                                   const Coverage& start_coverage) {
  ModelChoice c{fits.size() - 1, options.model ? "asked for" : ""};
  if (!options.model) {
    std::size_t largest = fits.size();
    for (std::size_t k = fits.size(); k-- > 0;) {
      if (fits[k].determined) {
        largest = k;
        break;
      }
    }
    if (largest == fits.size()) {
      return Error{fmt::format("{}; the samples cover {}: turn the sensor through all orientations",
                               fits.front().undetermined, start_coverage.describe())};
    }
    const double sigma2 = std::pow(fits[largest].sigma, 2);
    c.chosen = largest;
    for (std::size_t k = 0; k < largest; ++k) {
      if (!fits[k].determined) continue;
      bool beaten = false;
      std::string test;
      for (std::size_t j = k + 1; j <= largest && !beaten; ++j) {
        if (!fits[j].determined) continue;
        const double T = 2 * (fits[k].cost - fits[j].cost) / sigma2;
        const double dk = matrix_parameters(fits[j].model) - matrix_parameters(fits[k].model);
        const double critical = chi_square_quantile(1 - options.model_test_level, dk);
        beaten = T > critical;
        test = fmt::format(
            "{} would lower the cost by {:.3g} sigma^2, within the {:.3g} that chance gives {} more "
            "parameters at the {:g} level",
            to_string(fits[j].model), T, critical, dk, options.model_test_level);
        if (beaten) {
          c.reason = fmt::format("{} lowers the cost by {:.3g} sigma^2 over {}, more than the {:.3g} of chance",
                                 to_string(fits[j].model), T, to_string(fits[k].model), critical);
        }
      }
      if (!beaten) {
        c.chosen = k;
        c.reason = test;
        break;
      }
    }
    if (c.chosen == largest && c.reason.empty()) c.reason = "the only model the samples determine";
  }
  return c;
}

}  // namespace

Status MagCalibratorOptions::validate() const {
  if (auto valid = fit.validate(); !valid) return valid;
  if (per_cell < 1) return Error{"0 samples per direction cell: expected >= 1"};
  if (auto s = detail::check_loss_scale(loss_scale, "from the noise"); !s) return s;
  if (!(coverage_warning >= 0 && coverage_warning <= 1)) {
    return Error{fmt::format("coverage warning {}: expected a share of the sphere, 0..1", coverage_warning)};
  }
  if (!(model_test_level > 0 && model_test_level < 1)) {
    return Error{fmt::format("model test level {}: expected a probability in (0, 1)", model_test_level)};
  }
  if (jackknife_blocks < 0) return Error{fmt::format("{} jackknife blocks: expected >= 0", jackknife_blocks)};
  if (model == MagModel::planar && !planar) return Error{"model planar is asked for with `planar`, not `model`"};
  return Ok{};
}

MagCalibrator::MagCalibrator(MagCalibratorOptions options)
    : options_(std::move(options)), valid_(options_.validate()) {}

void MagCalibrator::add(const Samples& block) {
  if (!valid_) return;  // finish says why
  const auto& grid = model::SphereGrid::instance();
  Eigen::Index i = 0;
  while (i < block.cols()) {
    // Up to the next refit, so the running fit sees exactly the samples before it.
    const auto room = static_cast<Eigen::Index>(next_refit_ - seen());
    const Eigen::Index n = std::min(room, block.cols() - i);
    scatter_.add(block.middleCols(i, n));
    const std::size_t first = seen() - static_cast<std::size_t>(n);
    for (Eigen::Index k = 0; k < n; ++k) {
      const Eigen::Vector3d h = block.col(i + k);
      if (first + static_cast<std::size_t>(k) > 0) difference_squares_ += (h - last_).squaredNorm();
      last_ = h;
      // The squares' extremes: their roots (correctly rounded, so monotone) are the norms'.
      const double norm2 = h.squaredNorm();
      norm2_min_ = std::min(norm2_min_, norm2);
      norm2_max_ = std::max(norm2_max_, norm2);
      const std::uint64_t index = first + static_cast<std::size_t>(k);
      const std::uint64_t priority = priority_of(index);
      // Every cell full (so every cell seen) and none would keep it: the commonest case of a
      // long recording, decided before the direction is placed on the grid.
      if (thinning_ && full_cells_ == model::SphereGrid::kCells && priority >= largest_top_) continue;
      int cell = -1;
      if (running_) {
        cell = grid.cell(running_->A * (h - running_->b));
        seen_cells_[static_cast<std::size_t>(cell)] = true;
      }
      if (thinning_) {
        // Most samples of a long recording lose to their full cell's largest priority.
        const auto& heap = cells_[static_cast<std::size_t>(cell)];
        if (heap.size() >= options_.per_cell && priority >= heap.front().priority) continue;
      }
      kept_.push_back({h, index, priority, cell});
      if (thinning_) {
        place(kept_.size() - 1);
      } else if (kept_.size() >= capacity(options_) && running_) {
        // Memory is full: from now on each cell keeps its share.
        thinning_ = true;
        rebuild_cells(*running_, /*cells_known=*/true);  // each placed under running_ as it came
      } else if (kept_.size() >= 2 * capacity(options_)) {
        // Still no fit to sort by direction: keep a uniform half.
        std::nth_element(kept_.begin(), kept_.begin() + static_cast<std::ptrdiff_t>(capacity(options_)), kept_.end(),
                         [](const Kept& a, const Kept& b) { return a.priority < b.priority; });
        kept_.resize(capacity(options_));
      }
    }
    i += n;
    if (seen() >= next_refit_) refit();
  }
}

void MagCalibrator::refit() {
  next_refit_ *= 2;
  auto cal = li_calibration(Sensor::magnetometer, scatter_, options_.fit);
  if (!cal) return;  // not enough directions yet
  running_ = std::move(*cal);
  const auto& grid = model::SphereGrid::instance();
  seen_cells_ = {};
  for (Kept& s : kept_) {
    s.cell = grid.cell(running_->A * (s.h - running_->b));
    seen_cells_[static_cast<std::size_t>(s.cell)] = true;
  }
  if (thinning_) rebuild_cells(*running_, /*cells_known=*/true);
}

// Puts kept_[index] (just appended, its cell known) into its cell, or in the place of
// the cell's largest priority, or drops it.
void MagCalibrator::place(std::size_t index) {
  const Kept& s = kept_[index];
  auto& heap = cells_[static_cast<std::size_t>(s.cell)];
  if (heap.size() < options_.per_cell) {
    heap.push_back({s.priority, index});
    std::push_heap(heap.begin(), heap.end(), ByPriority{});
    if (heap.size() == options_.per_cell && ++full_cells_ == model::SphereGrid::kCells) update_largest_top();
    return;
  }
  const CellEntry top = heap.front();
  if (s.priority < top.priority) {
    // The cell's largest priority falls: the largest of all only if it was this one.
    const bool was_largest = top.priority == largest_top_;
    std::pop_heap(heap.begin(), heap.end(), ByPriority{});
    heap.back() = {s.priority, top.index};
    kept_[top.index] = s;
    std::push_heap(heap.begin(), heap.end(), ByPriority{});
    if (was_largest && full_cells_ == model::SphereGrid::kCells) update_largest_top();
  }
  kept_.pop_back();
}

// Sorts the kept samples into the cells of `cal`, each keeping its per_cell smallest
// priorities; `cells_known`: each sample's cell under `cal` is in it already.
void MagCalibrator::rebuild_cells(const Calibration& cal, bool cells_known) {
  const auto& grid = model::SphereGrid::instance();
  for (auto& c : cells_) c.clear();
  full_cells_ = 0;
  sort_kept_by_priority();
  // In order of priority each sample is its cell's next, or one more than a full cell keeps
  // (place would drop it): kept in place, in the buffer the samples are in (a fresh one is
  // megabytes of fresh pages, costly on a virtual machine).
  std::size_t kept = 0;
  for (std::size_t i = 0; i < kept_.size(); ++i) {
    Kept s = kept_[i];
    if (!cells_known) s.cell = grid.cell(cal.A * (s.h - cal.b));
    auto& heap = cells_[static_cast<std::size_t>(s.cell)];
    if (heap.size() >= options_.per_cell) continue;
    kept_[kept] = s;
    heap.push_back({s.priority, kept++});
    std::push_heap(heap.begin(), heap.end(), ByPriority{});
    if (heap.size() == options_.per_cell && ++full_cells_ == model::SphereGrid::kCells) update_largest_top();
  }
  kept_.resize(kept);
}

// kept_ in increasing priority (all distinct: the hash of distinct indices). The 16-byte
// keys are sorted, by their top 12 bits first (the hashes are uniform: a few keys a bucket,
// where a comparison sort of random keys mispredicts every other branch), and the 48-byte
// samples then moved once each, along the cycles of the permutation (no second buffer of
// samples).
void MagCalibrator::sort_kept_by_priority() {
  constexpr int kBucketBits = 12;
  const auto bucket = [](std::uint64_t priority) { return static_cast<std::size_t>(priority >> (64 - kBucketBits)); };
  std::vector<std::size_t> start((std::size_t{1} << kBucketBits) + 1, 0);
  for (const Kept& k : kept_) ++start[bucket(k.priority) + 1];
  for (std::size_t b = 1; b < start.size(); ++b) start[b] += start[b - 1];
  std::vector<CellEntry> order(kept_.size());
  {
    std::vector<std::size_t> next(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < kept_.size(); ++i) order[next[bucket(kept_[i].priority)]++] = {kept_[i].priority, i};
  }
  for (std::size_t b = 0; b + 1 < start.size(); ++b) {
    if (start[b + 1] - start[b] > 1) {
      std::sort(order.begin() + static_cast<std::ptrdiff_t>(start[b]),
                order.begin() + static_cast<std::ptrdiff_t>(start[b + 1]), ByPriority{});
    }
  }
  // order[i].index: where the sample that belongs at i is; set to i once it is there.
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (order[i].index == i) continue;
    const Kept first = kept_[i];
    std::size_t at = i;
    while (order[at].index != i) {
      const std::size_t from = order[at].index;
      kept_[at] = kept_[from];
      order[at].index = at;
      at = from;
    }
    kept_[at] = first;
    order[at].index = at;
  }
}

void MagCalibrator::update_largest_top() {
  largest_top_ = 0;
  for (const auto& heap : cells_) largest_top_ = std::max(largest_top_, heap.front().priority);
}

int MagCalibrator::covered_cells() const {
  int n = 0;
  for (bool c : seen_cells_) n += c ? 1 : 0;
  return n;
}

Coverage MagCalibrator::running_coverage() const {
  std::array<std::size_t, model::SphereGrid::kCells> counts{};
  for (std::size_t c = 0; c < counts.size(); ++c) counts[c] = seen_cells_[c] ? 1 : 0;
  return coverage_from_counts(counts);
}

Coverage MagCalibrator::coverage_under(const Calibration& cal) const { return coverage(kept_samples(), cal); }

Expected<Calibration> MagCalibrator::running_fit() const {
  if (!valid_) return valid_.error();
  return li_calibration(Sensor::magnetometer, scatter_, options_.fit);
}

Eigen::Matrix3Xd MagCalibrator::kept_samples() const {
  Eigen::Matrix3Xd x(3, static_cast<Eigen::Index>(kept_.size()));
  for (std::size_t i = 0; i < kept_.size(); ++i) x.col(static_cast<Eigen::Index>(i)) = kept_[i].h;
  return x;
}

// What finish fits: the kept samples thinned in the start's cells, without those far from
// it; how many the thinning kept; each fitted sample's place in the recording and its time block.
struct MagCalibrator::Fitted {
  Eigen::Matrix3Xd x;
  Eigen::Index balanced = 0;
  std::vector<std::uint64_t> index;
  std::vector<int> block;
};

Status MagCalibrator::check_ellipsoid(const Eigen::Matrix3Xd& all) const {
  // A turn about one axis cannot separate the offset along it from the field's size,
  // whatever the model. Seen from the samples' centre (no sphere fits them) they are a
  // ring, and the coverage names the two caps the turn never reached.
  if (const Status spread = check_ellipsoid_samples(scatter_); !spread) {
    const Eigen::Vector3d centre = all.rowwise().mean();
    return (Message{} << spread.error().message << "; the samples cover "
                      << coverage_of_directions(all.colwise() - centre).describe()
                      << "; or, for a turn about the vertical only (a table, a ground vehicle), "
                      << mention("MagCalibratorOptions::planar", "true") << " calibrates the horizontal field")
        .error(ErrorCode::not_determined);
  }
  // A driver that normalises its output (the SparkFun Razor's ROS driver publishes vectors of
  // norm 1e-4 T) leaves the direction only: no offset can be recovered from it.
  const double norm_min = std::sqrt(norm2_min_), norm_max = std::sqrt(norm2_max_);
  if (norm_max > 0 && norm_max - norm_min <= 1e-6 * norm_max) {
    return Error{fmt::format(
        "every one of the {} magnetometer samples has the norm {:.6g}: these are directions (a driver that "
        "normalises its output?), not a measured field, and no offset can be recovered from them; record the "
        "sensor's raw readings",
        seen(), norm_max)};
  }
  return Ok{};
}

MagCalibrator::Fitted MagCalibrator::fitted_samples(Calibration& start) const {
  MagCalibrator thinned = *this;
  thinned.rebuild_cells(start);
  const Eigen::Matrix3Xd balanced = thinned.kept_samples();
  Fitted out;
  out.x = balanced;
  out.balanced = balanced.cols();
  std::vector<Eigen::Index> kept(static_cast<std::size_t>(balanced.cols()));
  for (std::size_t i = 0; i < kept.size(); ++i) kept[i] = static_cast<Eigen::Index>(i);
  for (int pass = 0; pass < 3; ++pass) {
    std::vector<Eigen::Index> in = inliers(balanced, start);
    const bool same = in.size() == kept.size();
    kept = std::move(in);
    out.x = balanced(Eigen::all, kept);
    if (same) break;
    if (auto li = fit_li(Sensor::magnetometer, out.x, options_.fit)) start = std::move(*li);
  }
  // Each fitted sample's place in time, and its block: G contiguous stretches of the
  // recording, each at least 100 samples long.
  out.index.resize(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) out.index[i] = thinned.kept_[static_cast<std::size_t>(kept[i])].index;
  out.block = time_blocks(out.index);
  return out;
}

Expected<Calibration> MagCalibrator::calibration_of(MlFit& fit, const std::string& reason, const Eigen::Matrix3Xd& all,
                                                    const Fitted& fitted) const {
  Calibration cal = std::move(fit.calibration);
  cal.method = "ml";
  cal.samples = seen();
  cal.reference_estimated = !(options_.fit.reference > 0);
  cal.stats.norm_rms_before = norm_rms(all, cal.reference);
  cal.stats.norm_rms_after = norm_rms(all, cal);
  const double spread = std::sqrt(scatter_.covariance().trace() / 3);
  const double noise =
      std::sqrt(difference_squares_ / (2.0 * 3.0 * static_cast<double>(std::max<std::size_t>(seen(), 2) - 1)));
  if (auto s = check_fits_an_ellipsoid(cal.stats.norm_rms_after, spread, noise); !s) return s.error();
  if (auto s = apply_mag_bounds(cal, options_.bounds); !s) return s.error();
  MagnetometerQuality q;
  // The coverage with the heading error, and the description of the uncertainty: apart,
  // one on each core (each writes its own of q's fields).
  Coverage cov;
  on_both_cores(
      [&] {
        cov = coverage(all, cal);
        q.heading_error_deg = predict_heading_error(cal, fit.covariance).deg;
      },
      [&] { describe_uncertainty(fit, geometric_residuals(fitted.x, cal), fitted.index, q); });
  q.model = fit.model;
  q.model_reason = reason;
  q.loss = options_.loss;
  q.loss_scale = fit.loss_scale;
  q.downweighted = fit.downweighted;
  q.thinned = seen() - static_cast<std::size_t>(fitted.balanced);
  q.screened = static_cast<std::size_t>(fitted.balanced - fitted.x.cols());
  q.samples_seen = seen();
  q.samples_fitted = static_cast<std::size_t>(fitted.x.cols());
  q.residual_sigma = fit.sigma;
  q.coverage = cov.share;
  q.covered_cells = cov.covered_cells;
  for (const auto& m : cov.missing) {
    q.missing.push_back(fmt::format("{} ({} cell{})", m.direction, m.cells, m.cells == 1 ? "" : "s"));
  }
  if (cov.share < options_.coverage_warning) {
    cal.warnings.push_back(
        fmt::format("the samples cover only {}: turn the sensor through the missing orientations", cov.describe()));
  }
  cal.magnetometer_quality = std::move(q);
  return cal;
}

Expected<Calibration> MagCalibrator::finish() const {
  if (!valid_) return valid_.error();
  const Eigen::Matrix3Xd all = kept_samples();
  if (all.cols() < 10) {
    return Error{
        fmt::format("only {} magnetometer samples; a calibration needs thousands over all orientations", all.cols())};
  }
  if (options_.planar) return finish_planar(all);
  if (auto s = check_ellipsoid(all); !s) return s.error();

  // 1. The start; the kept samples thinned in its cells (so a long still pose weighs
  // as much as a quick sweep), and those near it.
  auto start = fit_li(Sensor::magnetometer, all, options_.fit);
  if (!start) start = running_fit();
  if (!start) start = sphere_start(all, options_.fit);
  if (!start) return start.error();
  const Fitted fitted = fitted_samples(*start);
  const Eigen::Matrix3Xd& x = fitted.x;

  // 2. The geometric fit for each candidate model.
  MlOptions ml;
  ml.loss = options_.loss;
  ml.loss_scale = options_.loss_scale;
  ml.max_iterations = options_.fit.max_iterations;
  std::vector<MagModel> models = options_.model
                                     ? std::vector<MagModel>{*options_.model}
                                     : std::vector<MagModel>{MagModel::hard, MagModel::diagonal, MagModel::full};
  // Largest first: the simpler models then start from its centre, which is close to
  // theirs. A misfit model (hard on soft iron) converges slowly, so the candidates stop
  // at a relative cost change of 1e-8 (1e-4 sigma^2 in the test's statistic for 10^4
  // samples) and the chosen one is polished.
  // The candidates' jackknife would go unused: the chosen one's errors are the polish's.
  if (models.size() > 1) ml.tolerance = 1e-8;
  const std::span<const int> candidate_blocks = models.size() > 1 ? std::span<const int>{} : fitted.block;
  MlOptions polishing = ml;
  polishing.tolerance = MlOptions{}.tolerance;
  std::vector<MlFit> fits(models.size());
  // The largest model is chosen whenever the samples support it: its polish runs on the
  // other core while the smaller ones are fitted (which keep that core busy only in part).
  std::future<Expected<MlFit>> largest_polished;
  for (std::size_t k = models.size(); k-- > 0;) {
    ml.model = models[k];
    const bool from_larger = k + 1 < models.size() && fits[k + 1].determined;
    auto fit = fit_ml(x, from_larger ? fits[k + 1].calibration : *start, ml, candidate_blocks);
    if (!fit) return fit.error();
    fits[k] = std::move(*fit);
    if (k > 0 && k + 1 == models.size() && fits[k].determined) {
      polishing.model = models[k];
      largest_polished = std::async(std::launch::async, [&x, &fitted, polishing, from = fits[k].calibration] {
        return fit_ml(x, from, polishing, fitted.block);
      });
    }
  }
  const Coverage start_coverage = coverage(x, *start);
  const auto choice = choose_model(fits, options_, start_coverage);
  if (!choice) return choice.error();
  const std::size_t chosen = choice->chosen;
  if (models.size() > 1 && fits[chosen].determined) {
    polishing.model = fits[chosen].model;
    ml.tolerance = polishing.tolerance;  // for the offset-only fit below, as for the polish
    auto polished = chosen + 1 == models.size() && largest_polished.valid()
                        ? largest_polished.get()
                        : fit_ml(x, fits[chosen].calibration, polishing, fitted.block);
    if (!polished) return polished.error();
    fits[chosen] = std::move(*polished);
  }
  MlFit& fit = fits[chosen];
  if (!fit.determined) {
    Message why;
    why << fmt::format("{}; the samples cover {}: turn the sensor through all orientations", fit.undetermined,
                       start_coverage.describe());
    if (fit.model != MagModel::hard) {
      ml.model = MagModel::hard;
      auto hard = fit_ml(x, *start, ml);
      if (hard && hard->determined) {
        why << ", or use " << mention("MagCalibratorOptions::model", "hard")
            << " (an offset only), which these samples do determine";
      }
    }
    return why.error(ErrorCode::not_determined);
  }

  // 3. The calibration, its checks and what it reports.
  return calibration_of(fit, choice->reason, all, fitted);
}

bool set_mag_model(MagCalibratorOptions& o, std::string_view name) {
  o.model.reset();
  o.planar = name == "planar";
  for (MagModel k : {MagModel::hard, MagModel::diagonal, MagModel::full}) {
    if (name == to_string(k)) o.model = k;
  }
  return o.planar || o.model || name == "auto";
}

std::vector<int> MagCalibrator::time_blocks(const std::vector<std::uint64_t>& index) const {
  const auto G = static_cast<std::uint64_t>(
      std::min<std::size_t>(static_cast<std::size_t>(std::max(options_.jackknife_blocks, 0)), seen() / 100));
  std::vector<int> block;
  if (G >= 2) {
    for (const std::uint64_t i : index) block.push_back(static_cast<int>(i * G / seen()));
  }
  return block;
}

Expected<Calibration> MagCalibrator::finish_planar(const Eigen::Matrix3Xd& all) const {
  if (options_.fit.reference > 0) {
    return (Message{} << mention("MagCalibratorOptions::planar", "true")
                      << " calibrates the horizontal field only, whose size it estimates in the input's unit: drop "
                      << mention("MagCalibratorOptions::fit.reference"))
        .error(ErrorCode::invalid_option);
  }
  PlanarOptions po;
  po.loss = options_.loss;
  po.loss_scale = options_.loss_scale;
  po.max_iterations = options_.fit.max_iterations;
  const MagBounds& bounds = options_.bounds;
  po.max_axis_ratio = bounds.enabled && bounds.strict ? bounds.max_axis_ratio : INFINITY;
  std::vector<std::uint64_t> index;
  for (const Kept& k : kept_) index.push_back(k.index);
  auto fit = fit_planar(all, po, time_blocks(index));
  if (!fit) return fit.error();
  Calibration cal = std::move(fit->calibration);
  cal.samples = seen();
  cal.stats.norm_rms_before = norm_rms(all, cal.reference);
  cal.stats.norm_rms_after = norm_rms(all, cal);
  if (bounds.enabled && fit->axis_ratio > bounds.max_axis_ratio) {
    cal.warnings.push_back(fmt::format(
        "the ellipse's axes differ {:.2f}-fold (the limit is {:.2f}x): a magnet or iron too close? (beyond the "
        "strict bounds; kept)",
        fit->axis_ratio, bounds.max_axis_ratio));
  }
  const Eigen::Vector3d& n = fit->axis;
  MagnetometerQuality q;
  q.model = MagModel::planar;
  q.model_reason = fmt::format(
      "asked for: turns about the axis ({:.3f}, {:.3f}, {:.3f}); x_hat's first two components are the horizontal "
      "field, its third the distance from the turn's plane; headings hold while the sensor stays as level as it was",
      n[0], n[1], n[2]);
  q.loss = options_.loss;
  q.loss_scale = fit->loss_scale;
  q.downweighted = fit->downweighted;
  q.samples_seen = seen();
  q.thinned = seen() - static_cast<std::size_t>(all.cols());
  q.screened = fit->screened;
  q.samples_fitted = static_cast<std::size_t>(all.cols()) - fit->screened;
  q.residual_sigma = fit->sigma;
  q.coverage = fit->covered_sectors / static_cast<double>(kHeadingSectors);
  q.covered_cells = fit->covered_sectors;
  q.missing = fit->missing;
  q.heading_error_deg = fit->heading_error_deg;
  q.jackknife_blocks = fit->jackknife_blocks;
  q.uncertainty_ratio = fit->white_to_honest;
  q.uncertainty_reason =
      fit->jackknife_blocks > 0
          ? fmt::format(
                "the jackknife over {} time blocks; the centre's errors {:.2f}x the white-noise figure (the "
                "plane's tilt enters with its white-noise error)",
                fit->jackknife_blocks, fit->white_to_honest)
          : "white-noise errors only (too short a recording for a jackknife over time)";
  if (q.coverage < options_.coverage_warning) {
    cal.warnings.push_back(fmt::format("the turn covers only {} of {} sectors of 10 deg: turn it all the way round",
                                       fit->covered_sectors, kHeadingSectors));
  }
  // Out of its plane the field's vertical part leaks into the horizontal one.
  if (fit->tilt_spread > 0.05) {
    cal.warnings.push_back(fmt::format(
        "the samples stray from the turn's plane by {:.0f} % of the radius: the turn was not level, and the "
        "headings err by about as much where it tilted",
        100 * fit->tilt_spread));
  }
  cal.magnetometer_quality = std::move(q);
  return cal;
}

}  // namespace triax
