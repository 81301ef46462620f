#include "triax/quality/still_sample_stream.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "../io/huge_pages.hpp"
#include "gravity_norms.hpp"
#include "kth_smallest.hpp"

namespace triax {
namespace {

// The rows whose median places the window: an eighth of the recording, and at least 4096.
// A hand's motion wanders over tens of seconds: on a 10^6-row tumble at 100 Hz the median of
// the first 4096 rows was 2.2 % from the whole's, of the first 125,000 0.2 %.
std::size_t rows_before_window(std::size_t expected_rows) { return std::max<std::size_t>(4096, expected_rows / 8); }

}  // namespace

StillSampleStream::StillSampleStream(const Calibration* accel, double still_tolerance, double margin)
    : margin_(margin) {
  search_.tolerance = still_tolerance;
  if (accel) search_.A_g = accel->A, search_.b_g = accel->b;
}

void StillSampleStream::add(const Samples& acc, const Samples& mag, std::size_t expected_rows) {
  if (acc.cols() != mag.cols()) mismatched_ = true;  // not the same instants: finish gives none
  if (mismatched_) return;
  expected_rows_ = std::max(expected_rows_, expected_rows);
  if (expected_rows_ > norm_.capacity()) {
    // Room for every row the recording may have: only the pages the kept samples fill are
    // ever touched (the buffers' elements are left unset), so nothing is moved as they grow.
    const std::size_t room = expected_rows_ + expected_rows_ / 16;
    acc_.reserve(3 * room);
    mag_.reserve(3 * room);
    norm_.reserve(room);
    io::detail::advise_huge_pages(acc_.data(), 3 * room * sizeof(double));
    io::detail::advise_huge_pages(mag_.data(), 3 * room * sizeof(double));
    io::detail::advise_huge_pages(norm_.data(), room * sizeof(double));
  }
  // Each sample written at the next place, which moves on only if it is kept: no branch
  // on the norm, which the motion makes unpredictable. The buffers shrink to what is kept.
  std::size_t kept = norm_.size();
  const auto n = static_cast<std::size_t>(acc.cols());
  norm_.resize(kept + n);
  acc_.resize(3 * (kept + n));
  mag_.resize(3 * (kept + n));
  // The norms a stretch at a time, before the samples are placed: where each sample goes
  // depends on the last one's norm, and waiting for each square root in turn was most of
  // the time.
  constexpr Eigen::Index kStretch = 256;
  double norms[kStretch];
  for (Eigen::Index i = 0; i < acc.cols(); ++i) {
    if (i % kStretch == 0) {
      const Eigen::Index m = std::min(kStretch, acc.cols() - i);
      // As find_still_samples takes them, so that the norms are the same bits.
      detail::gravity_norms(acc, search_, i, m, norms);
    }
    const double norm = norms[i % kStretch];
    // Element by element: a copy of three doubles became a call to memcpy each.
    for (int k = 0; k < 3; ++k) {
      acc_[3 * kept + static_cast<std::size_t>(k)] = acc(k, i);
      mag_[3 * kept + static_cast<std::size_t>(k)] = mag(k, i);
    }
    norm_[kept] = norm;
    ++seen_;
    if (!window_open_) {
      ++kept;
      if (seen_ >= rows_before_window(expected_rows_)) {
        norm_.resize(kept);
        kept = open_window();
        norm_.resize(kept + n - static_cast<std::size_t>(i) - 1);
      }
      continue;
    }
    const bool in = norm >= low_ && norm <= high_;
    kept += in ? 1 : 0;
    below_ += norm < low_ ? 1 : 0;
    above_ += in || norm < low_ ? 0 : 1;  // and NaN, whose bits sort above every number's
  }
  norm_.resize(kept);
  acc_.resize(3 * kept);
  mag_.resize(3 * kept);
}

std::size_t StillSampleStream::open_window() {
  const double median = detail::kth_smallest_nonnegative(norm_, norm_.size() / 2);
  const double half_width = search_.tolerance + margin_;
  low_ = median * (1 - half_width);
  high_ = median * (1 + half_width);
  window_open_ = true;
  // Those held so far that the window leaves out, counted as the later ones are.
  std::size_t kept = 0;
  for (std::size_t i = 0; i < norm_.size(); ++i) {
    const double norm = norm_[i];
    if (norm >= low_ && norm <= high_) {
      std::copy_n(&acc_[3 * i], 3, &acc_[3 * kept]);
      std::copy_n(&mag_[3 * i], 3, &mag_[3 * kept]);
      norm_[kept++] = norm;
    } else if (norm < low_) {
      ++below_;
    } else {
      ++above_;
    }
  }
  return kept;
}

std::optional<StillSamples> StillSampleStream::finish() const {
  if (seen_ == 0 || mismatched_) return std::nullopt;
  // The median of every norm is the k-th of those kept, k counted past those below.
  const std::size_t k = seen_ / 2;
  if (k < below_ || k - below_ >= norm_.size()) return std::nullopt;
  const double median = detail::kth_smallest_nonnegative(norm_, k - below_);
  StillSamples still = search_;
  // Every still norm inside the window: the nearest number outside it on either side is not
  // still, and a norm further out is further from the median still.
  if (window_open_) {
    const double outside_low = std::nextafter(low_, -std::numeric_limits<double>::infinity());
    const double outside_high = std::nextafter(high_, std::numeric_limits<double>::infinity());
    if (still.within(outside_low, median) || still.within(outside_high, median)) return std::nullopt;
  }
  still.index.reserve(norm_.size());  // at most; only the pages written to are touched
  still.gravity_norm.reserve(norm_.size());
  for (std::size_t i = 0; i < norm_.size(); ++i) {
    if (still.within(norm_[i], median)) {
      still.index.push_back(static_cast<Eigen::Index>(i));
      still.gravity_norm.push_back(norm_[i]);
    }
  }
  return still;
}

Eigen::Map<const Eigen::Matrix3Xd> StillSampleStream::accelerometer() const {
  return {acc_.data(), 3, static_cast<Eigen::Index>(norm_.size())};
}

Eigen::Map<const Eigen::Matrix3Xd> StillSampleStream::magnetometer() const {
  return {mag_.data(), 3, static_cast<Eigen::Index>(norm_.size())};
}

}  // namespace triax
