#include "triax/core/two_halves.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

namespace triax {
namespace {

// Every index once: below the threshold in one call, above it in pieces (eight, of n / 8
// rounded up) that meet.
TEST(InTwoHalves, CoversEveryIndexOnce) {
  for (const long n : {0L, 1L, 7L, 4095L, 4096L, 4097L, 100001L}) {
    std::vector<int> hits(static_cast<std::size_t>(n), 0);
    std::atomic<int> calls{0};
    in_two_halves(n, 4096L, [&](long first, long end) {
      for (long i = first; i < end; ++i) ++hits[static_cast<std::size_t>(i)];
      ++calls;
    });
    for (const int h : hits) ASSERT_EQ(h, 1);
    const long piece = (n + 7) / 8;
    EXPECT_EQ(calls.load(), n >= 4096 && second_core() ? (n + piece - 1) / piece : 1) << n;
  }
}

// Each of the two tasks runs once, whichever thread takes it.
TEST(OnBothCores, RunsEachTaskOnce) {
  for (int round = 0; round < 100; ++round) {
    std::atomic<int> first{0}, second{0};
    on_both_cores([&] { ++first; }, [&] { ++second; });
    ASSERT_EQ(first.load(), 1);
    ASSERT_EQ(second.load(), 1);
  }
}

// A piece that throws: the exception comes out here, and only once no piece is running
// any more (a piece on the helper may hold references into this frame), never as
// std::terminate.
TEST(InTwoHalves, AThrowComesOutOnceNoPieceRuns) {
  if (!second_core()) GTEST_SKIP() << "one core: no helper";
  for (int trial = 0; trial < 50; ++trial) {
    std::atomic<int> running{0};
    try {
      in_two_halves(80000L, 1L, [&](long first, long) {
        ++running;
        volatile double sink = 0;
        for (int i = 0; i < 20000; ++i) sink = sink + i;
        --running;
        if (first == 20000) throw std::runtime_error("third piece");
      });
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "third piece");
      EXPECT_EQ(running.load(), 0);
    }
  }
}

// Two threads at once, and a loop inside a piece: every call covers its range (the helper
// serves one offer at a time; the others' owners take all their pieces themselves).
TEST(InTwoHalves, CallersAtOnceAndNestedCallsFinish) {
  constexpr long n = 50000;
  auto count_all = [&] {
    std::vector<int> hits(static_cast<std::size_t>(n), 0);
    in_two_halves(n, 1L, [&](long first, long end) {
      for (long i = first; i < end; ++i) ++hits[static_cast<std::size_t>(i)];
      std::atomic<long> inner{0};
      in_two_halves(1000L, 1L, [&](long a, long b) { inner += b - a; });
      EXPECT_EQ(inner.load(), 1000);
    });
    long total = 0;
    for (const int h : hits) total += h == 1 ? 1 : 0;
    return total;
  };
  long other = 0;
  std::thread t([&] { other = count_all(); });
  const long here = count_all();
  t.join();
  EXPECT_EQ(here, n);
  EXPECT_EQ(other, n);
}

// A child of fork() (Python's multiprocessing, a Dask worker) has no helper thread: its
// calls start their own instead of waiting for the parent's.
TEST(InTwoHalves, WorksInAChildOfFork) {
  std::atomic<long> sum{0};
  in_two_halves(10000L, 1L, [&](long first, long end) { sum += end - first; });
  ASSERT_EQ(sum.load(), 10000);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    alarm(20);  // a hang fails the test instead of stopping the run
    std::atomic<long> in_child{0};
    in_two_halves(10000L, 1L, [&](long first, long end) { in_child += end - first; });
    _exit(in_child.load() == 10000 ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "the child hung or crashed (status " << status << ")";
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace triax
