#include "quality/kth_smallest.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "triax/sim/random.hpp"

namespace triax::detail {
namespace {

double by_nth_element(std::vector<double> v, std::size_t k) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// Every k of small sets, and a spread of k of large ones, against nth_element: values over
// many binades, repeated values, zeros, subnormals and infinity, at every bin count.
TEST(KthSmallest, IsNthElementsValue) {
  sim::Random rng(5);
  for (const std::size_t n : {1, 2, 3, 17, 1000, 1023, 1025, 20000, 300000}) {
    std::vector<double> v(n);
    for (double& x : v) x = std::abs(rng.normal()) * std::pow(10.0, rng.uniform(-3, 3));
    if (n > 10) {
      v[0] = 0.0, v[1] = std::numeric_limits<double>::denorm_min(), v[2] = INFINITY;
      for (std::size_t i = 3; i < n / 4; ++i) v[i] = v[n - 1 - i];  // repeats
    }
    const std::size_t step = n <= 1000 ? 1 : n / 97;
    for (std::size_t k = 0; k < n; k += step)
      ASSERT_EQ(kth_smallest_nonnegative(v, k), by_nth_element(v, k)) << n << " " << k;
    ASSERT_EQ(kth_smallest_nonnegative(v, n - 1), by_nth_element(v, n - 1));
  }
}

TEST(KthSmallest, AllTheSame) {
  const std::vector<double> v(5000, 2.5);
  EXPECT_EQ(kth_smallest_nonnegative(v, 0), 2.5);
  EXPECT_EQ(kth_smallest_nonnegative(v, 4999), 2.5);
}

}  // namespace
}  // namespace triax::detail
