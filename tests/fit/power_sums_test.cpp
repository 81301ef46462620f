#include "fit/power_sums.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include "triax/sim/random.hpp"

namespace triax {
namespace {

using Row = Eigen::Array<double, 1, 256>;

// Powers of random differences, as a block of li's samples gives them.
struct Block {
  Row pu, pv, pw[5];
};
Block random_block(std::uint64_t seed) {
  sim::Random rng(seed);
  Block b;
  Row u, v, w;
  for (int t = 0; t < 256; ++t) u[t] = 30 * rng.normal(), v[t] = 30 * rng.normal(), w[t] = 30 * rng.normal();
  b.pu = u * u;
  b.pv = v;
  b.pw[0].setOnes();
  for (int c = 1; c < 5; ++c) b.pw[c] = b.pw[c - 1] * w;
  return b;
}

// Each kernel's C sums are, bit for bit, Eigen's .sum() of u^a v^b times w^c over the block.
template <int C>
void expect_eigens_sums(const Block& b) {
  const Row uv = b.pu * b.pv;
  const double* pw[5] = {b.pw[0].data(), b.pw[1].data(), b.pw[2].data(), b.pw[3].data(), b.pw[4].data()};
#if defined(__SSE2__)
  double sse2[C];
  detail::power_sums_sse2<C>(b.pu.data(), b.pv.data(), pw, sse2);
  for (int c = 0; c < C; ++c) EXPECT_EQ(sse2[c], (uv * b.pw[c]).sum()) << "SSE2, C " << C << ", c " << c;
  if (detail::has_avx2()) {
    double avx2[C];
    detail::power_sums_avx2<C>(b.pu.data(), b.pv.data(), pw, avx2);
    for (int c = 0; c < C; ++c) EXPECT_EQ(avx2[c], (uv * b.pw[c]).sum()) << "AVX2, C " << C << ", c " << c;
  }
#else
  GTEST_SKIP() << "no SSE2: the power sums are Eigen's own";
#endif
}

TEST(PowerSums, BothKernelsGiveEigensSumsBitForBit) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Block b = random_block(seed);
    expect_eigens_sums<1>(b);
    expect_eigens_sums<2>(b);
    expect_eigens_sums<3>(b);
    expect_eigens_sums<4>(b);
    expect_eigens_sums<5>(b);
  }
}

}  // namespace
}  // namespace triax
