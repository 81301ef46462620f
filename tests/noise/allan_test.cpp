#include "triax/noise/allan.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "triax/sim/random.hpp"

namespace triax {
namespace {

// allantools' oadev, written out: phase = [0, cumsum(y) / rate], then for each m the
// direct O(N m) sum of squared second differences, divided by 2 n (m / rate)^2.
std::vector<double> reference_oadev(const std::vector<double>& y, const std::vector<std::size_t>& factors,
                                    double rate) {
  std::vector<double> phase(y.size() + 1, 0.0);
  for (std::size_t i = 0; i < y.size(); ++i) phase[i + 1] = phase[i] + y[i] / rate;
  std::vector<double> out;
  for (std::size_t m : factors) {
    const std::size_t n = phase.size() - 2 * m;
    long double s = 0;
    for (std::size_t i = 0; i < n; ++i) {
      // The sums spelled out as in the definition: averages of m samples each.
      long double a = 0, b = 0;
      for (std::size_t k = 0; k < m; ++k) {
        a += y[i + k];
        b += y[i + m + k];
      }
      const long double v = (b - a) / rate;
      s += v * v;
    }
    out.push_back(static_cast<double>(std::sqrt(s / (2.0L * n)) / (static_cast<long double>(m) / rate)));
  }
  return out;
}

TEST(Allan, FactorsAreLogSpacedAndLeaveTwoPairs) {
  const auto f = averaging_factors(1000, 10);
  EXPECT_EQ(f.front(), 1u);
  EXPECT_EQ(f.back(), 398u);  // 10^2.6; 10^2.7 = 501 > (1000 - 1) / 2
  for (std::size_t k = 1; k < f.size(); ++k) EXPECT_GT(f[k], f[k - 1]);
  EXPECT_TRUE(averaging_factors(2, 10).empty());
}

TEST(Allan, MatchesTheDirectSumExactly) {
  sim::Random rng(8);
  for (std::size_t n : {50u, 777u, 5000u}) {
    std::vector<double> y(n);
    double walk = 0;
    for (auto& v : y) {
      walk += 1e-3 * rng.normal();
      v = 0.37 + rng.normal() + walk;  // an offset, white noise and a random walk
    }
    const auto factors = averaging_factors(n, 10);
    for (int threads : {1, 2}) {
      OverlappingAllan allan(factors, threads);
      // In uneven pieces, as a reader delivers them.
      for (std::size_t i = 0; i < n;) {
        const std::size_t take = std::min<std::size_t>(n - i, 1 + (i * 7919) % 1000);
        allan.add(y.data() + i, take);
        i += take;
      }
      const auto r = allan.result();
      const auto expected = reference_oadev(y, factors, 100.0);
      ASSERT_EQ(r.deviation.size(), expected.size());
      for (std::size_t k = 0; k < expected.size(); ++k) {
        EXPECT_NEAR(r.deviation[k] / expected[k], 1.0, 1e-9) << "n " << n << " m " << factors[k];
        EXPECT_EQ(r.pairs[k], n + 1 - 2 * factors[k]);
      }
    }
  }
}

// White noise of sigma per sample: sigma(m) = sigma / sqrt(m).
TEST(Allan, WhiteNoiseFallsAsOneOverRootM) {
  sim::Random rng(3);
  const std::size_t n = 400000;
  std::vector<float> y(n);
  for (auto& v : y) v = static_cast<float>(0.01 * rng.normal());
  const auto factors = averaging_factors(n, 5, 1000);
  OverlappingAllan allan(factors);
  allan.add(y.data(), n);
  const auto r = allan.result();
  for (std::size_t k = 0; k < factors.size(); ++k) {
    const double expected = 0.01 / std::sqrt(static_cast<double>(factors[k]));
    // Relative standard error of an overlapping estimate is about sqrt(m / n) or better.
    const double tol = 5 * std::sqrt(static_cast<double>(factors[k]) / static_cast<double>(n)) + 0.005;
    EXPECT_NEAR(r.deviation[k] / expected, 1.0, tol) << factors[k];
  }
}

}  // namespace
}  // namespace triax
