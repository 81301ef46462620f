#include "quality/still_cosines.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/has_avx2.hpp"
#include "triax/sim/random.hpp"

namespace triax::detail {
namespace {

// Four at a time and one at a time: the same cosines, bit for bit, and the same samples
// without one (a field of norm 0, where the sample is the offset itself), under a full
// symmetric S and a calibrated accelerometer, for stretches of every length's tail.
TEST(StillCosines, FourAtATimeAreOneAtATimeBitForBit) {
  if (!has_avx2()) GTEST_SKIP() << "no AVX2 on this processor";
  sim::Random rng(21);
  constexpr Eigen::Index kSamples = 3000;
  Eigen::Matrix3Xd acc(3, kSamples), mag(3, kSamples);
  const Eigen::Vector3d b = rng.normal3(30.0);
  for (Eigen::Index i = 0; i < kSamples; ++i) {
    acc.col(i) = 9.81 * rng.unit_vector() + rng.normal3(0.05);
    mag.col(i) = i % 101 == 0 ? b : Eigen::Vector3d(b + 48 * rng.unit_vector() + rng.normal3(0.3));
  }
  StillSamples still;
  Eigen::Matrix3d A_g = Eigen::Matrix3d::Identity() + 0.01 * Eigen::Matrix3d::Random();
  still.A_g = A_g;
  still.b_g = rng.normal3(0.1);
  for (Eigen::Index i = 0; i < kSamples; i += 1 + (i % 3)) {
    still.index.push_back(i);
    still.gravity_norm.push_back(still.gravity(acc, i).norm());
  }
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity() + 0.05 * Eigen::Matrix3d::Random();
  const Eigen::Matrix3d S = 0.5 * (M + M.transpose());
  const std::size_t count = still.index.size();
  for (const std::size_t n : {count, std::size_t{1}, std::size_t{6}, std::size_t{255}}) {
    std::vector<double> four(n), one(n);
    std::unique_ptr<bool[]> four_usable(new bool[n]), one_usable(new bool[n]);
    still_cosines(acc, mag, still, S, b, 0, n, four.data(), four_usable.get(), true);
    still_cosines(acc, mag, still, S, b, 0, n, one.data(), one_usable.get(), false);
    std::size_t without = 0;
    for (std::size_t t = 0; t < n; ++t) {
      ASSERT_EQ(four_usable[t], one_usable[t]) << "sample " << t;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(four[t]), std::bit_cast<std::uint64_t>(one[t]))
          << "sample " << t << ": " << four[t] << " against " << one[t];
      without += one_usable[t] ? 0 : 1;
    }
    if (n == count) {
      EXPECT_GT(without, 0u);  // the offset itself was among them
    }
  }
}

}  // namespace
}  // namespace triax::detail
