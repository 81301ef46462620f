// A loop over [0, n) whose iterations are independent (each writes only its own elements),
// on both cores: the same bits as on one, in about half the time. Below `min_parallel`, or
// on one core, all on this thread.
//
// The range is cut into a few pieces that this thread and one helper thread (started once,
// kept waiting) take in turn. This thread never waits for the helper to start: when the
// other core is busy (another fit, the gravity check's search), it does every piece itself
// instead of waiting for a thread the scheduler has not run yet; it waits only for a piece
// the helper has begun.
#pragma once

#include <cstddef>
#include <thread>
#include <type_traits>

namespace triax {

inline bool second_core() {
  static const bool two = std::thread::hardware_concurrency() > 1;
  return two;
}

namespace detail {
// `run(context, first, end)` over pieces of [0, n), shared with the helper thread; a throw
// is rethrown here once every piece begun has ended.
void share_pieces(std::size_t n, void (*run)(void*, std::size_t, std::size_t), void* context);
}  // namespace detail

// `work(first, end)` over pieces that cover [0, n) once each, or once for [0, n).
template <class Index, class Work>
void in_two_halves(Index n, Index min_parallel, Work&& work) {
  if (n < min_parallel || n < Index{2} || !second_core()) {
    work(Index{0}, n);
    return;
  }
  using Function = std::remove_reference_t<Work>;
  auto run = [](void* context, std::size_t first, std::size_t end) {
    (*static_cast<Function*>(context))(static_cast<Index>(first), static_cast<Index>(end));
  };
  detail::share_pieces(static_cast<std::size_t>(n), run, const_cast<void*>(static_cast<const void*>(&work)));
}

// first() and second(), which need nothing of each other, at once: one of them on the helper
// thread when it is free (else both on this one, in turn).
template <class First, class Second>
void on_both_cores(First&& first, Second&& second) {
  in_two_halves(2, 2, [&](int begin, int end) {
    for (int piece = begin; piece < end; ++piece) {
      if (piece == 0) {
        first();
      } else {
        second();
      }
    }
  });
}

}  // namespace triax
