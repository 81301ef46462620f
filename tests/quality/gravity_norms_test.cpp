#include "quality/gravity_norms.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <vector>

#include "core/has_avx2.hpp"
#include "triax/sim/random.hpp"

namespace triax::detail {
namespace {

// Four at a time and one at a time: the same norms, bit for bit, under a calibrated
// accelerometer and as recorded, from any first sample and for every tail's length.
TEST(GravityNorms, FourAtATimeAreOneAtATimeBitForBit) {
  if (!has_avx2()) GTEST_SKIP() << "no AVX2 on this processor";
  sim::Random rng(34);
  constexpr Eigen::Index kSamples = 2000;
  Eigen::Matrix3Xd acc(3, kSamples);
  for (Eigen::Index i = 0; i < kSamples; ++i) acc.col(i) = 9.81 * rng.unit_vector() + rng.normal3(0.5);
  StillSamples calibrated;
  calibrated.A_g = Eigen::Matrix3d::Identity() + 0.02 * Eigen::Matrix3d::Random();
  calibrated.b_g = rng.normal3(0.2);
  for (const StillSamples& search : {StillSamples{}, calibrated}) {
    for (const Eigen::Index first : {Eigen::Index{0}, Eigen::Index{3}}) {
      for (const Eigen::Index n : {kSamples - first, Eigen::Index{1}, Eigen::Index{7}}) {
        std::vector<double> four(static_cast<std::size_t>(n)), one(static_cast<std::size_t>(n));
        gravity_norms(acc, search, first, n, four.data(), true);
        gravity_norms(acc, search, first, n, one.data(), false);
        for (Eigen::Index t = 0; t < n; ++t) {
          const auto k = static_cast<std::size_t>(t);
          ASSERT_EQ(std::bit_cast<std::uint64_t>(four[k]), std::bit_cast<std::uint64_t>(one[k]))
              << "sample " << first + t << ": " << four[k] << " against " << one[k];
          ASSERT_EQ(one[k], search.gravity(acc, first + t).norm());
        }
      }
    }
  }
}

}  // namespace
}  // namespace triax::detail
