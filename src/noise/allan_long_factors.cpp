#include "allan_long_factors.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <thread>

#include "second_difference_sum.hpp"

namespace triax {
namespace {

// Pairs summed a tile at a time: three tiles of every channel stay in the second-level cache.
constexpr std::size_t kTile = 8192;

// S_p, S_{p+1}, ... of every channel, re-made from the samples.
class PhaseCursor {
 public:
  PhaseCursor(std::size_t start, const std::vector<ChannelPhase>& channels, std::size_t every)
      : channels_(&channels), next_(start / every * every), phase_(channels.size()) {
    for (std::size_t c = 0; c < channels.size(); ++c) phase_[c] = channels[c].checkpoints[start / every];
    target_ = start;
  }

  // out[c][t] = S_{p+t} for t < count, p the cursor's position; then p += count.
  Status take(std::size_t count, std::size_t samples, SampleRows& rows, std::vector<std::vector<double>>& y,
              std::vector<std::vector<double>>& out) {
    if (auto s = catch_up(samples, rows, y); !s) return s;
    const std::size_t readable = std::min(count, samples - std::min(samples, next_));
    if (readable > 0) {
      if (auto s = rows(next_, readable, y); !s) return s;
    }
    const std::size_t n = channels_->size();
    out.resize(n);
    for (auto& o : out) o.resize(count);
    if (n == 3) {
      running_sums<3>(readable, y, out);
    } else {
      for (std::size_t c = 0; c < n; ++c) running_sum(c, readable, y, out);
    }
    for (std::size_t c = 0; c < n; ++c) {
      for (std::size_t t = readable; t < count; ++t) out[c][t] = phase_[c];  // S_samples, the last
    }
    next_ += readable;
    target_ = next_;
    return Ok{};
  }

 private:
  // From the checkpoint up to the first index asked for.
  Status catch_up(std::size_t samples, SampleRows& rows, std::vector<std::vector<double>>& y) {
    while (next_ < target_) {
      const std::size_t count = std::min({kTile, target_ - next_, samples - next_});
      if (auto s = rows(next_, count, y); !s) return s;
      for (std::size_t c = 0; c < channels_->size(); ++c) {
        const double offset = (*channels_)[c].offset;
        double phase = phase_[c];
        for (std::size_t t = 0; t < count; ++t) phase += y[c][t] - offset;
        phase_[c] = phase;
      }
      next_ += count;
    }
    return Ok{};
  }

  // As the first pass: S_{j+1} = S_j + (y_j - offset).
  void running_sum(std::size_t c, std::size_t count, const std::vector<std::vector<double>>& y,
                   std::vector<std::vector<double>>& out) {
    const double offset = (*channels_)[c].offset;
    double phase = phase_[c];
    for (std::size_t t = 0; t < count; ++t) {
      out[c][t] = phase;
      phase += y[c][t] - offset;
    }
    phase_[c] = phase;
  }
  // The same for N channels side by side: N chains of additions in flight, not one.
  template <std::size_t N>
  void running_sums(std::size_t count, const std::vector<std::vector<double>>& y,
                    std::vector<std::vector<double>>& out) {
    std::array<double, N> phase, offset;
    std::array<const double*, N> v;
    std::array<double*, N> o;
    for (std::size_t c = 0; c < N; ++c) {
      phase[c] = phase_[c];
      offset[c] = (*channels_)[c].offset;
      v[c] = y[c].data();
      o[c] = out[c].data();
    }
    for (std::size_t t = 0; t < count; ++t) {
      for (std::size_t c = 0; c < N; ++c) {
        o[c][t] = phase[c];
        phase[c] += v[c][t] - offset[c];
      }
    }
    for (std::size_t c = 0; c < N; ++c) phase_[c] = phase[c];
  }

  const std::vector<ChannelPhase>* channels_;
  std::size_t next_;    // the sample that makes the next phase value
  std::size_t target_;  // the first phase index wanted
  std::vector<double> phase_;
};

// One group of factors in step over the pair index, sharing the cursor of S_i.
Status sum_group(const std::vector<std::size_t>& factors, const std::vector<std::size_t>& group, std::size_t samples,
                 const std::vector<ChannelPhase>& channels, SampleRows rows, std::size_t every,
                 std::vector<std::vector<double>>& sums, std::atomic<std::size_t>& done,
                 const std::function<void()>& after_tile) {
  const std::size_t n_channels = channels.size();
  std::size_t longest = 0;  // pairs of the shortest factor
  std::vector<PhaseCursor> middle, last;
  for (std::size_t k : group) {
    longest = std::max(longest, samples + 1 - 2 * factors[k]);
    middle.emplace_back(factors[k], channels, every);
    last.emplace_back(2 * factors[k], channels, every);
  }
  PhaseCursor first(0, channels, every);
  std::vector<std::vector<double>> y, s0, s1, s2;
  for (std::size_t i = 0; i < longest; i += kTile) {
    const std::size_t tile = std::min(kTile, longest - i);
    if (auto s = first.take(tile, samples, rows, y, s0); !s) return s;
    for (std::size_t g = 0; g < group.size(); ++g) {
      const std::size_t k = group[g];
      const std::size_t pairs = samples + 1 - 2 * factors[k];
      if (i >= pairs) continue;
      const std::size_t n = std::min(tile, pairs - i);
      if (auto s = middle[g].take(n, samples, rows, y, s1); !s) return s;
      if (auto s = last[g].take(n, samples, rows, y, s2); !s) return s;
      for (std::size_t c = 0; c < n_channels; ++c) {
        sums[k][c] += second_difference_sum(s0[c].data(), s1[c].data(), s2[c].data(), n);
      }
    }
    done += tile;
    if (after_tile) after_tile();
  }
  return Ok{};
}

}  // namespace

Expected<std::vector<std::vector<double>>> long_factor_sums(const std::vector<std::size_t>& factors,
                                                            std::size_t samples,
                                                            const std::vector<ChannelPhase>& channels,
                                                            const std::function<Expected<SampleRows>()>& open_rows,
                                                            const LongFactorOptions& options) {
  std::vector<std::vector<double>> sums(factors.size(), std::vector<double>(channels.size(), 0.0));
  if (factors.empty()) return sums;
  // Factors dealt out in turn, longest first: the groups' work (their pairs) comes out even.
  const std::size_t n_groups =
      std::clamp<std::size_t>(static_cast<std::size_t>(std::max(1, options.threads)), 1, factors.size());
  std::vector<std::vector<std::size_t>> groups(n_groups);
  for (std::size_t k = 0; k < factors.size(); ++k) groups[k % n_groups].push_back(k);
  std::size_t total = 0;
  for (const auto& g : groups) {
    std::size_t longest = 0;
    for (std::size_t k : g) longest = std::max(longest, samples + 1 - 2 * factors[k]);
    total += longest;
  }
  std::vector<Status> status(n_groups, Ok{});
  std::atomic<std::size_t> done{0};
  auto run = [&](std::size_t g, const std::function<void()>& after_tile) {
    auto rows = open_rows();
    if (!rows) {
      status[g] = rows.error();
      return;
    }
    status[g] =
        sum_group(factors, groups[g], samples, channels, std::move(*rows), options.every, sums, done, after_tile);
  };
  {
    std::vector<std::jthread> others;
    for (std::size_t g = 1; g < n_groups; ++g) others.emplace_back(run, g, std::function<void()>{});
    // The progress from the calling thread only.
    std::function<void()> report;
    if (options.progress) report = [&] { options.progress(done.load(), total); };
    run(0, report);
  }
  if (options.progress) options.progress(total, total);
  for (auto& s : status) {
    if (!s) return s.error();
  }
  return sums;
}

}  // namespace triax
