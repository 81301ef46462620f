#include "quality/batch_arccos.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "core/has_avx2.hpp"
#include "triax/sim/random.hpp"

namespace triax::detail {
namespace {

// Distance in units in the last place between two doubles of the same sign.
std::uint64_t ulps(double a, double b) {
  const auto x = static_cast<std::int64_t>(std::bit_cast<std::uint64_t>(a));
  const auto y = static_cast<std::int64_t>(std::bit_cast<std::uint64_t>(b));
  return static_cast<std::uint64_t>(std::llabs(x - y));
}

// A grid over [-1, 1], random values, and the places where the method changes: 0, +-1/2
// and their neighbours, and the ends, where acos falls to 0 as a square root.
std::vector<double> cosines() {
  std::vector<double> c;
  constexpr int kGrid = 2000001;
  for (int i = 0; i < kGrid; ++i) c.push_back(-1.0 + 2.0 * i / (kGrid - 1));
  sim::Random rng(3);
  for (int i = 0; i < 200000; ++i) c.push_back(rng.uniform(-1, 1));
  for (const double at : {0.0, 0.5, 1.0}) {
    for (const double sign : {1.0, -1.0}) {
      double v = sign * at;
      for (int k = 0; k < 50; ++k) {
        c.push_back(v);
        v = std::nextafter(v, 0.0);
      }
      v = sign * at;
      for (int k = 0; k < 50 && std::abs(v) < 1; ++k) c.push_back(v = std::nextafter(v, sign * 2));
    }
  }
  for (double tiny = 1e-300; tiny < 1e-3; tiny *= 1e7) c.push_back(tiny), c.push_back(-tiny);
  return c;
}

// Each within 1 ulp of the true value, so within 2 of std::acos's (itself within 1);
// in fact within 1 (a measured property, held to).
TEST(BatchArccos, WithinOneUlpOfStdAcos) {
  const std::vector<double> c = cosines();
  std::vector<double> out(c.size());
  batch_arccos(c.data(), out.data(), c.size());
  std::uint64_t worst = 0;
  double worst_at = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const std::uint64_t u = ulps(out[i], std::acos(c[i]));
    if (u > worst) worst = u, worst_at = c[i];
  }
  EXPECT_LE(worst, 1u) << "at " << worst_at;
  EXPECT_EQ(out[0], M_PI);  // acos(-1)
}

TEST(BatchArccos, EndsAndOutsideTheDomain) {
  const double c[6] = {1.0, -1.0, 0.0, -0.0, 1.5, NAN};
  double out[6];
  batch_arccos(c, out, 6);
  EXPECT_EQ(out[0], 0.0);
  EXPECT_EQ(out[1], M_PI);
  EXPECT_EQ(out[2], M_PI_2);
  EXPECT_EQ(out[3], M_PI_2);
  EXPECT_TRUE(std::isnan(out[4]));
  EXPECT_TRUE(std::isnan(out[5]));
}

// Four at a time and one at a time, every length's tail included: the same bits.
TEST(BatchArccos, FourAtATimeAndOneAtATimeGiveTheSameBits) {
  if (!has_avx2()) GTEST_SKIP() << "no AVX2 on this processor";
  const std::vector<double> c = cosines();
  for (const std::size_t n : {c.size(), std::size_t{1}, std::size_t{3}, std::size_t{7}, std::size_t{257}}) {
    std::vector<double> four(n), one(n);
    batch_arccos(c.data() + 5, four.data(), n, true);
    batch_arccos(c.data() + 5, one.data(), n, false);
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(four[i]), std::bit_cast<std::uint64_t>(one[i])) << "at " << c[i + 5];
    }
  }
}

}  // namespace
}  // namespace triax::detail
