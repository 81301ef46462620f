// A loop over [0, n) whose iterations are independent (each writes only its own elements),
// split at n / 2 with the first half on a second thread: the same bits as on one thread, in
// about half the time. Below `min_parallel` (where starting a thread, some tens of
// microseconds, would cost more than it saves) or on one core, all on this thread.
#pragma once

#include <cstddef>
#include <thread>

namespace triax {

inline bool second_core() {
  static const bool two = std::thread::hardware_concurrency() > 1;
  return two;
}

// `work(first, end)` for [0, n / 2) and [n / 2, n), or once for [0, n).
template <class Index, class Work>
void in_two_halves(Index n, Index min_parallel, Work&& work) {
  if (n < min_parallel || !second_core()) {
    work(Index{0}, n);
    return;
  }
  const Index half = n / 2;
  std::thread first([&] { work(Index{0}, half); });
  struct Join {
    std::thread& thread;
    ~Join() { thread.join(); }  // also when this half throws
  } join{first};
  work(half, n);
}

}  // namespace triax
