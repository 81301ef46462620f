#include "triax/core/two_halves.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace triax {
namespace {

// Every index once, below the threshold (one call) and above it (two halves that meet).
TEST(InTwoHalves, CoversEveryIndexOnce) {
  for (const long n : {0L, 1L, 7L, 4095L, 4096L, 100001L}) {
    std::vector<int> hits(static_cast<std::size_t>(n), 0);
    std::atomic<int> calls{0};
    in_two_halves(n, 4096L, [&](long first, long end) {
      for (long i = first; i < end; ++i) ++hits[static_cast<std::size_t>(i)];
      ++calls;
    });
    for (const int h : hits) ASSERT_EQ(h, 1);
    EXPECT_EQ(calls.load(), n >= 4096 && second_core() ? 2 : 1) << n;
  }
}

// A throw in this thread's half still waits for the other (no std::terminate).
TEST(InTwoHalves, AThrowWaitsForTheOtherHalf) {
  if (!second_core()) GTEST_SKIP() << "one core: no second half";
  bool other_done = false;
  EXPECT_THROW(in_two_halves(10000L, 1L,
                             [&](long first, long) {
                               if (first == 0) {
                                 other_done = true;
                                 return;
                               }
                               throw std::runtime_error("second half");
                             }),
               std::runtime_error);
  EXPECT_TRUE(other_done);
}

}  // namespace
}  // namespace triax
