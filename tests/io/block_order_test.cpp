// The reader's scheduling of blocks (io/file_blocks.hpp): parsed in any order on every
// worker, taken up one at a time in file order, in a bounded number of states.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "io/file_blocks.hpp"
#include "triax/sim/random.hpp"

namespace triax::io::detail {
namespace {

struct Parsed {
  std::uint64_t block = UINT64_MAX;
};

// Blocks of random cost: each parsed once, before it is taken up; taken up in order, never
// two at once; at most workers + 1 states ever used.
TEST(BlockOrder, TakenUpInOrderOnceParsed) {
  for (const int workers : {1, 2, 3}) {
    constexpr std::uint64_t count = 200;
    sim::Random rng(static_cast<std::uint64_t>(workers));
    std::vector<int> cost(count);
    for (int& c : cost) c = static_cast<int>(rng.uniform(0, 200));
    std::vector<std::atomic<int>> worked(count);
    std::vector<std::uint64_t> order;
    std::set<const Parsed*> states;
    std::mutex states_mutex;
    std::atomic<int> taking{0};
    bool overlapped = false;
    for_each_block_in_order<Parsed>(
        workers, count,
        [&](std::uint64_t k, Parsed& p) {
          std::this_thread::sleep_for(std::chrono::microseconds(cost[k]));
          p.block = k;
          ++worked[k];
          std::lock_guard lock(states_mutex);
          states.insert(&p);
        },
        [&](std::uint64_t k, const Parsed& p) {
          if (taking.fetch_add(1) != 0) overlapped = true;
          EXPECT_EQ(p.block, k);  // its own state, with its own block in it
          order.push_back(k);
          std::this_thread::sleep_for(std::chrono::microseconds(cost[count - 1 - k]));
          taking.fetch_sub(1);
          return true;
        });
    ASSERT_EQ(order.size(), count) << workers << " workers";
    for (std::uint64_t k = 0; k < count; ++k) {
      EXPECT_EQ(order[k], k);
      EXPECT_EQ(worked[k].load(), 1);
    }
    EXPECT_FALSE(overlapped);
    EXPECT_LE(states.size(), static_cast<std::size_t>(workers == 1 ? 1 : workers + 1));
  }
}

// A take_up that says stop: nothing after it is taken up, and the blocks not begun then
// are not parsed.
TEST(BlockOrder, AStopEndsTheTakingUp) {
  constexpr std::uint64_t count = 100, bad = 37;
  std::atomic<std::uint64_t> parsed{0};
  std::vector<std::uint64_t> order;
  for_each_block_in_order<Parsed>(
      2, count,
      [&](std::uint64_t k, Parsed& p) {
        p.block = k;
        ++parsed;
      },
      [&](std::uint64_t k, const Parsed&) {
        order.push_back(k);
        return k != bad;
      });
  ASSERT_EQ(order.size(), bad + 1);
  EXPECT_EQ(order.back(), bad);
  EXPECT_LE(parsed.load(), bad + 1 + 3);  // those begun before the stop, at most one a state
}

}  // namespace
}  // namespace triax::io::detail
