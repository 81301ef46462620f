#include "triax/noise/allan.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <thread>

namespace triax {

std::vector<std::size_t> averaging_factors(std::size_t n_samples, int per_decade, std::size_t max_factor) {
  std::vector<std::size_t> out;
  if (n_samples < 3 || per_decade < 1) return out;
  std::size_t top = (n_samples - 1) / 2;
  if (max_factor > 0) top = std::min(top, max_factor);
  for (int k = 0;; ++k) {
    const double m = std::floor(std::pow(10.0, static_cast<double>(k) / per_decade) + 1e-9);
    if (m > static_cast<double>(top)) break;
    const auto mi = static_cast<std::size_t>(m);
    if (out.empty() || out.back() != mi) out.push_back(mi);
  }
  return out;
}

std::vector<std::size_t> averaging_factors(std::size_t n_samples, TauSpacing spacing, int per_decade,
                                           std::size_t max_factor) {
  if (spacing == TauSpacing::per_decade) return averaging_factors(n_samples, per_decade, max_factor);
  std::vector<std::size_t> out;
  if (n_samples < 3) return out;
  std::size_t top = (n_samples - 1) / 2;
  if (max_factor > 0) top = std::min(top, max_factor);
  if (spacing == TauSpacing::all) {
    for (std::size_t m = 1; m <= top; ++m) out.push_back(m);
  } else if (spacing == TauSpacing::octave) {
    for (std::size_t m = 1; m <= top; m *= 2) out.push_back(m);
  } else {
    for (std::size_t decade = 1; decade <= top; decade *= 10) {
      for (std::size_t f : {1u, 2u, 4u}) {
        if (f * decade <= top) out.push_back(f * decade);
      }
    }
  }
  return out;
}

OverlappingAllan::OverlappingAllan(std::vector<std::size_t> factors, int threads)
    : factors_(std::move(factors)), sums_(factors_.size(), 0.0), next_pair_(factors_.size(), 0), threads_(threads) {
  const std::size_t m_max = factors_.empty() ? 1 : *std::max_element(factors_.begin(), factors_.end());
  block_ = std::max<std::size_t>(1u << 16, 1);
  ring_.assign(2 * m_max + block_ + 1, 0.0);
  ring_[0] = 0.0;  // S_0
}

void OverlappingAllan::add(const double* y, std::size_t count) { add_any(y, count); }
void OverlappingAllan::add(const float* y, std::size_t count) { add_any(y, count); }

template <class T>
void OverlappingAllan::add_any(const T* y, std::size_t count) {
  if (count == 0) return;
  if (samples_ == 0) offset_ = static_cast<double>(y[0]);
  const std::size_t size = ring_.size();
  std::size_t k = 0;
  while (k < count) {
    // Up to the next flush, in a tight loop.
    const std::size_t take = std::min(count - k, block_ - pending_);
    double phase = phase_;
    std::size_t write = write_;
    for (std::size_t t = 0; t < take; ++t) {
      phase += static_cast<double>(y[k + t]) - offset_;
      if (++write == size) write = 0;
      ring_[write] = phase;
    }
    phase_ = phase;
    write_ = write;
    samples_ += take;
    pending_ += take;
    k += take;
    if (pending_ == block_) flush();
  }
}

void OverlappingAllan::accumulate(std::size_t k, std::size_t last_i) {
  const std::size_t m = factors_[k];
  std::size_t i = next_pair_[k];
  const std::size_t size = ring_.size();
  double sum = 0.0;
  while (i <= last_i) {
    // A stretch in which none of S_i, S_{i+m}, S_{i+2m} wraps around the ring.
    const std::size_t r0 = i % size, r1 = (i + m) % size, r2 = (i + 2 * m) % size;
    std::size_t run = last_i - i + 1;
    run = std::min({run, size - r0, size - r1, size - r2});
    using Map = Eigen::Map<const Eigen::ArrayXd>;
    const Map s0(ring_.data() + r0, static_cast<Eigen::Index>(run));
    const Map s1(ring_.data() + r1, static_cast<Eigen::Index>(run));
    const Map s2(ring_.data() + r2, static_cast<Eigen::Index>(run));
    sum += (s2 - 2.0 * s1 + s0).square().sum();
    i += run;
  }
  sums_[k] += sum;
  next_pair_[k] = i;
}

void OverlappingAllan::flush() {
  pending_ = 0;
  // The newest phase index is samples_; pair i needs i + 2m <= samples_.
  const std::size_t newest = samples_;
  std::vector<std::size_t> work;
  for (std::size_t k = 0; k < factors_.size(); ++k) {
    if (newest >= 2 * factors_[k] && next_pair_[k] <= newest - 2 * factors_[k]) work.push_back(k);
  }
  auto run = [&](std::size_t first, std::size_t step) {
    for (std::size_t w = first; w < work.size(); w += step) accumulate(work[w], newest - 2 * factors_[work[w]]);
  };
  const int threads = threads_ > 0 ? threads_ : (std::thread::hardware_concurrency() > 1 && work.size() > 4 ? 2 : 1);
  if (threads > 1) {
    std::thread other(run, 1, 2);
    run(0, 2);
    other.join();
  } else {
    run(0, 1);
  }
}

OverlappingAllan::Result OverlappingAllan::result() {
  flush();
  Result r;
  r.factors = factors_;
  r.pairs = next_pair_;
  r.deviation.assign(factors_.size(), 0.0);
  for (std::size_t k = 0; k < factors_.size(); ++k) {
    const std::size_t n = next_pair_[k];
    const double m = static_cast<double>(factors_[k]);
    if (n >= 2) r.deviation[k] = std::sqrt(sums_[k] / (2.0 * static_cast<double>(n))) / m;
  }
  return r;
}

}  // namespace triax
