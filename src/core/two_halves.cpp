#include "triax/core/two_halves.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>

namespace triax::detail {
namespace {

// A loop offered to the helper: its pieces are taken from `next` by whichever thread comes.
struct Offer {
  void (*run)(void*, std::size_t, std::size_t) = nullptr;
  void* context = nullptr;
  std::size_t n = 0, piece = 1;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  bool joined = false;  // under Helper::mutex: the helper took the offer
  bool left = false;    // under Helper::mutex: and has taken its last piece
  std::exception_ptr error;

  // Pieces until none is left (or one threw); the first error is kept.
  void take_pieces() {
    while (!failed.load(std::memory_order_relaxed)) {
      const std::size_t first = next.fetch_add(piece);
      if (first >= n) return;
      try {
        run(context, first, std::min(n, first + piece));
      } catch (...) {
        if (!failed.exchange(true)) error = std::current_exception();
      }
    }
  }
};

// One thread for the whole process, waiting for offers. Never destroyed (a thread still
// waiting at exit is fine; a destroyed mutex it waits on is not).
struct Helper {
  std::mutex mutex;
  std::condition_variable offered, left;
  std::deque<Offer*> offers;
  pid_t pid = ::getpid();

  void serve() {
    std::unique_lock lock(mutex);
    while (true) {
      offered.wait(lock, [&] { return !offers.empty(); });
      Offer* offer = offers.front();
      offers.pop_front();
      offer->joined = true;
      lock.unlock();
      offer->take_pieces();
      lock.lock();
      offer->left = true;  // the offer's owner may return now: `offer` is not touched again
      left.notify_all();
    }
  }
};

// The helper of this process: a child of fork() has none of its parent's threads, so it
// starts its own (the parent's, with whatever state its mutex was in, is left alone).
Helper& helper() {
  static std::atomic<Helper*> current{nullptr};
  static std::mutex starting;
  const pid_t pid = ::getpid();
  Helper* h = current.load(std::memory_order_acquire);
  if (h && h->pid == pid) return *h;
  std::lock_guard lock(starting);
  h = current.load(std::memory_order_acquire);
  if (h && h->pid == pid) return *h;
  h = new Helper;
  std::thread([h] { h->serve(); }).detach();
  current.store(h, std::memory_order_release);
  return *h;
}

}  // namespace

void share_pieces(std::size_t n, void (*run)(void*, std::size_t, std::size_t), void* context) {
  // Eight pieces: small enough that a helper starting late still takes a share, large
  // enough that taking one costs nothing beside it.
  Offer offer;
  offer.run = run;
  offer.context = context;
  offer.n = n;
  offer.piece = (n + 7) / 8;
  Helper& h = helper();
  {
    std::lock_guard lock(h.mutex);
    h.offers.push_back(&offer);
  }
  h.offered.notify_one();
  offer.take_pieces();
  std::unique_lock lock(h.mutex);
  if (!offer.joined) {
    h.offers.erase(std::find(h.offers.begin(), h.offers.end(), &offer));
  } else {
    h.left.wait(lock, [&] { return offer.left; });
  }
  lock.unlock();
  if (offer.error) std::rethrow_exception(offer.error);
}

}  // namespace triax::detail
