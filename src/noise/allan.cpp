#include "triax/noise/allan.hpp"

#include <algorithm>
#include <cmath>
#include <new>
#include <thread>

#include "../io/huge_pages.hpp"
#include "second_difference_sum.hpp"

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
  blocks_.push_back(new_block());
  blocks_.front()[0] = 0.0;  // S_0
  checkpoints_.push_back(0.0);
}

OverlappingAllan::OverlappingAllan(FactorRule rule, int threads)
    : OverlappingAllan(std::vector<std::size_t>{}, threads) {
  rule_ = rule;
}

OverlappingAllan::Block OverlappingAllan::new_block() {
  if (!spare_.empty()) {
    Block b = std::move(spare_.back());
    spare_.pop_back();
    return b;
  }
  constexpr std::size_t kBytes = kBlock * sizeof(double);
  auto* p = static_cast<double*>(std::aligned_alloc(std::size_t{2} << 20, kBytes));
  if (p == nullptr) throw std::bad_alloc();
  io::detail::advise_huge_pages(p, kBytes);
  return Block(p);
}

void OverlappingAllan::add(const double* y, std::size_t count) { add_any(y, count); }
void OverlappingAllan::add(const float* y, std::size_t count) { add_any(y, count); }

template <class T>
void OverlappingAllan::add_any(const T* y, std::size_t count) {
  if (count == 0) return;
  if (samples_ == 0) offset_ = static_cast<double>(y[0]);
  std::size_t k = 0;
  while (k < count) {
    // Up to the next flush or the end of a phase block, in a tight loop.
    const std::size_t j = samples_ + 1;  // index of the next phase value
    if (j / kBlock - first_block_ == blocks_.size()) blocks_.push_back(new_block());
    const std::size_t take = std::min({count - k, kFlush - pending_, kBlock - j % kBlock});
    double* out = phase_at(j);
    double phase = phase_;
    for (std::size_t t = 0; t < take; ++t) {
      phase += static_cast<double>(y[k + t]) - offset_;
      out[t] = phase;
    }
    phase_ = phase;
    if (j % kBlock == 0) checkpoints_.push_back(out[0]);
    samples_ += take;
    pending_ += take;
    k += take;
    if (pending_ == kFlush) flush();
  }
}

void OverlappingAllan::accumulate(std::size_t k, std::size_t last_i) {
  const std::size_t m = factors_[k];
  std::size_t i = next_pair_[k];
  double sum = 0.0;
  while (i <= last_i) {
    // A stretch in which none of S_i, S_{i+m}, S_{i+2m} crosses into another block.
    const std::size_t run =
        std::min({last_i - i + 1, kBlock - i % kBlock, kBlock - (i + m) % kBlock, kBlock - (i + 2 * m) % kBlock});
    sum += second_difference_sum(phase_at(i), phase_at(i + m), phase_at(i + 2 * m), run);
    i += run;
  }
  sums_[k] += sum;
  next_pair_[k] = i;
}

void OverlappingAllan::add_rule_factors() {
  // The factors for samples_ + 1 samples are those with 2 m <= samples_: every one a pair
  // reaches now, a prefix-extension of those before.
  const auto all = averaging_factors(samples_ + 1, rule_->spacing, rule_->per_decade, rule_->max_factor);
  for (std::size_t k = factors_.size(); k < all.size(); ++k) {
    factors_.push_back(all[k]);
    sums_.push_back(0.0);
    next_pair_.push_back(0);
  }
}

void OverlappingAllan::release_unneeded() {
  // A factor still to come (no cap on the rule) may start from S_0: keep everything.
  if (rule_ && rule_->max_factor == 0) return;
  std::size_t lowest = samples_ + 1;
  for (std::size_t k = 0; k < factors_.size(); ++k) lowest = std::min(lowest, next_pair_[k]);
  if (rule_) {
    const auto capped =
        averaging_factors(2 * rule_->max_factor + 1, rule_->spacing, rule_->per_decade, rule_->max_factor);
    if (capped.size() > factors_.size()) lowest = 0;
  }
  while (blocks_.size() > 1 && (first_block_ + 1) * kBlock <= lowest) {
    if (spare_.size() < 2) spare_.push_back(std::move(blocks_.front()));
    blocks_.pop_front();
    ++first_block_;
  }
}

void OverlappingAllan::flush() {
  pending_ = 0;
  if (rule_) add_rule_factors();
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
  release_unneeded();
}

double OverlappingAllan::deviation(double sum, std::size_t pairs, std::size_t m) {
  return pairs >= 2 ? std::sqrt(sum / (2.0 * static_cast<double>(pairs))) / static_cast<double>(m) : 0.0;
}

OverlappingAllan::Result OverlappingAllan::result() {
  flush();
  // A rule's factors: those of averaging_factors(samples_), at least two pairs each.
  std::size_t count = factors_.size();
  if (rule_) {
    while (count > 0 && 2 * factors_[count - 1] + 1 > samples_) --count;
  }
  Result r;
  r.factors.assign(factors_.begin(), factors_.begin() + static_cast<std::ptrdiff_t>(count));
  r.pairs.assign(next_pair_.begin(), next_pair_.begin() + static_cast<std::ptrdiff_t>(count));
  r.deviation.assign(count, 0.0);
  for (std::size_t k = 0; k < count; ++k) r.deviation[k] = deviation(sums_[k], next_pair_[k], factors_[k]);
  return r;
}

}  // namespace triax
