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

// The phase is kept in blocks of 2^16 values: sums whose three terms fall in different blocks,
// against the definition summed in long double.
TEST(Allan, SumsAcrossPhaseBlocksMatchTheDefinition) {
  sim::Random rng(21);
  const std::size_t n = 300000;
  std::vector<double> y(n);
  for (auto& v : y) v = 2.5 + rng.normal();
  const std::vector<std::size_t> factors{1, 7, 65535, 65536, 65537, 100000, 149999};
  OverlappingAllan allan(factors, 2);
  for (std::size_t i = 0; i < n;) {
    const std::size_t take = std::min<std::size_t>(n - i, 40000 + (i * 31) % 50000);
    allan.add(y.data() + i, take);
    i += take;
  }
  const auto r = allan.result();
  std::vector<long double> phase(n + 1, 0.0L);
  for (std::size_t i = 0; i < n; ++i) phase[i + 1] = phase[i] + (y[i] - y[0]);
  for (std::size_t k = 0; k < factors.size(); ++k) {
    const std::size_t m = factors[k], pairs = n + 1 - 2 * m;
    long double s = 0;
    for (std::size_t i = 0; i < pairs; ++i) {
      const long double d = phase[i + 2 * m] - 2 * phase[i + m] + phase[i];
      s += d * d;
    }
    const double expected = static_cast<double>(std::sqrt(s / (2.0L * pairs)) / m);
    EXPECT_NEAR(r.deviation[k] / expected, 1.0, 1e-9) << m;
    EXPECT_EQ(r.pairs[k], pairs);
  }
}

// A text file's length is learnt at its end: the rule's engine gives, to the last bit, what
// the factor list of that length gives, with or without a cap, for every spacing.
TEST(Allan, AFactorRuleEqualsTheListOfTheFinalLength) {
  sim::Random rng(5);
  for (std::size_t n : {4u, 1000u, 131072u, 200001u}) {
    std::vector<double> y(n);
    double walk = 0;
    for (auto& v : y) {
      walk += 1e-3 * rng.normal();
      v = -1.5 + rng.normal() + walk;
    }
    for (TauSpacing spacing : {TauSpacing::per_decade, TauSpacing::octave, TauSpacing::decade, TauSpacing::all}) {
      for (std::size_t cap : {std::size_t{0}, std::size_t{300}, std::size_t{70000}}) {
        if (spacing == TauSpacing::all && (cap == 0 || cap > 300) && n > 1000) continue;  // n m sums: too slow
        const auto factors = averaging_factors(n, spacing, 10, cap);
        OverlappingAllan listed(factors, 1);
        OverlappingAllan ruled(FactorRule{spacing, 10, cap}, 1);
        for (std::size_t i = 0; i < n;) {
          const std::size_t take = std::min<std::size_t>(n - i, 1 + (i * 7919) % 90000);
          listed.add(y.data() + i, take);
          ruled.add(y.data() + i, take);
          i += take;
        }
        const auto a = listed.result(), b = ruled.result();
        ASSERT_EQ(b.factors, factors) << n << " cap " << cap;
        EXPECT_EQ(b.pairs, a.pairs);
        EXPECT_EQ(b.deviation, a.deviation) << n << " cap " << cap;
      }
    }
  }
}

// With a cap, only the last 2 m_max phase values (and the block being filled) are held, however
// long the recording; without one, every value is, as the largest factor needs.
TEST(Allan, ACapBoundsThePhaseHeld) {
  std::vector<double> y(1u << 16, 0.5);
  OverlappingAllan capped(FactorRule{TauSpacing::per_decade, 10, 1000}, 1);
  OverlappingAllan open(FactorRule{TauSpacing::per_decade, 10, 0}, 1);
  // Ten of the engine's phase blocks: the capped one holds the block its longest factor
  // reads from and the newest, whatever the length; the open one holds them all.
  for (int i = 0; i < 40; ++i) {
    capped.add(y.data(), y.size());
    open.add(y.data(), y.size());
  }
  EXPECT_LE(capped.phase_values_held(), 3 * OverlappingAllan::kCheckpointEvery);
  EXPECT_GE(open.phase_values_held(), 40u << 16);
  EXPECT_EQ(capped.result().factors.back(), 1000u);
}

}  // namespace
}  // namespace triax
