#include "triax/io/median_step.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "triax/sim/random.hpp"

namespace triax::io {
namespace {

std::int64_t median_of_all(std::vector<std::int64_t> steps) {
  auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  return *mid;
}

// Counted by value or kept one by one, the median is the one of every step: for a clock's
// ticks, for jitter at nanoseconds (past the counted values), and for gaps beyond 32 bits.
TEST(MedianStep, EqualsTheMedianOfEveryStep) {
  sim::Random rng(4);
  struct Case {
    const char* name;
    std::int64_t jitter_ns;
    double gap_share;
  };
  for (const Case& c : {Case{"ticks", 0, 0.0}, Case{"rounded", 300, 0.01}, Case{"jitter", 200000, 0.0},
                        Case{"jitter and gaps", 200000, 0.05}}) {
    for (std::size_t n : {2u, 3u, 1000u, 300001u}) {
      MedianStep median;
      std::vector<std::int64_t> steps;
      std::int64_t t = 1'700'000'000'000'000'000;  // a ROS epoch stamp
      median.add(t);
      for (std::size_t i = 1; i < n; ++i) {
        std::int64_t step =
            5'000'000 + static_cast<std::int64_t>(rng.uniform(0.0, 1.0) * static_cast<double>(c.jitter_ns));
        if (rng.uniform() < c.gap_share) step += 7'000'000'000;  // a 7 s gap: beyond 32 bits
        t += step;
        median.add(t);
        steps.push_back(step);
      }
      EXPECT_EQ(median.steps(), n - 1);
      EXPECT_EQ(median.median(), median_of_all(steps)) << c.name << " n " << n;
    }
  }
  MedianStep none;
  EXPECT_EQ(none.median(), 0);
  none.add(5);
  EXPECT_EQ(none.median(), 0);
}

}  // namespace
}  // namespace triax::io
