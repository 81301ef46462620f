#include "triax/io/median_step.hpp"

#include <algorithm>
#include <limits>

namespace triax::io {
namespace {

constexpr std::size_t kMostValuesCounted = std::size_t{1} << 16;

template <class T>
std::int64_t middle(std::vector<T>& v) {
  auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return static_cast<std::int64_t>(*mid);
}

}  // namespace

void MedianStep::add(std::int64_t t_ns) {
  if (!started_) {
    started_ = true;
    last_ = t_ns;
    return;
  }
  const std::int64_t step = t_ns - last_;
  last_ = t_ns;
  ++steps_;
  if (one_by_one_) {
    keep(step);
    return;
  }
  // A clock's steps repeat: the last count is the likely one.
  if (cached_count_ != nullptr && step == cached_step_) {
    ++*cached_count_;
    return;
  }
  auto [it, inserted] = counts_.try_emplace(step, 0);
  ++it->second;
  // (unordered_map's references stay valid across rehashing.)
  cached_step_ = step;
  cached_count_ = &it->second;
  if (inserted && counts_.size() > kMostValuesCounted) keep_one_by_one();
}

void MedianStep::keep(std::int64_t step) {
  if (wide_.empty() && step >= 0 && step <= std::numeric_limits<std::uint32_t>::max()) {
    narrow_.push_back(static_cast<std::uint32_t>(step));
    return;
  }
  if (wide_.empty()) {
    wide_.assign(narrow_.begin(), narrow_.end());
    narrow_ = {};
  }
  wide_.push_back(step);
}

void MedianStep::keep_one_by_one() {
  one_by_one_ = true;
  for (const auto& [step, count] : counts_) {
    for (std::size_t i = 0; i < count; ++i) keep(step);
  }
  counts_ = {};
  cached_count_ = nullptr;
}

std::int64_t MedianStep::median() {
  if (steps_ == 0) return 0;
  if (one_by_one_) return wide_.empty() ? middle(narrow_) : middle(wide_);
  // The value at sorted position steps_ / 2, as nth_element over every step would find.
  std::vector<std::pair<std::int64_t, std::size_t>> sorted(counts_.begin(), counts_.end());
  std::sort(sorted.begin(), sorted.end());
  std::size_t below = 0;
  for (const auto& [step, count] : sorted) {
    below += count;
    if (below > steps_ / 2) return step;
  }
  return sorted.back().first;
}

}  // namespace triax::io
