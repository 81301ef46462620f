// A text file as blocks of whole lines, for parsing on several cores: block k holds the lines
// that start in its bytes. Each worker reads its block itself (from one byte before, to see
// whether a line starts at its first, to the end of the line its last byte is in), parses
// it, and takes it up when the blocks before it have been, so that what depends on order
// (the errors, the time order, the rows' place) is done in file order. Internal header.
#pragma once

#include <algorithm>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/core/unset_allocator.hpp"

namespace triax::io::detail {

// For file_being_mapped(): the path of the file a FileBlocks mapped last, while it is mapped
// (null: none).
void set_file_being_mapped(const char* path);

// One block: its bytes at `data`, read into `buffer` (`padding` bytes more than it holds) or
// in the file's mapping; its lines' bytes are data[begin, end); `error` says why it could
// not be read.
struct FileBlock {
  UnsetVector<char> buffer;  // read into, not zeroed first (its padding is)
  const char* data = nullptr;
  std::size_t begin = 0, end = 0;
  std::uint64_t end_offset = 0;  // in the file, for the progress
  std::string error;
};

class FileBlocks {
 public:
  // `padding`: the bytes every buffer has beyond what it holds (for word-wide reads).
  // Mapped when file_mapping_allowed() and the file is a regular one, else read by copies.
  FileBlocks(std::FILE* file, std::string path, std::uint64_t total_bytes, std::size_t block_bytes,
             std::size_t padding);
  ~FileBlocks();
  FileBlocks(const FileBlocks&) = delete;
  FileBlocks& operator=(const FileBlocks&) = delete;

  // Passes over a UTF-8 byte order mark and the first `lines` lines (a preamble, a header):
  // the blocks start after them. How many there were (fewer in a file that ends first).
  Expected<std::uint64_t> skip_lines(std::uint64_t lines);

  std::uint64_t count() const { return count_; }
  // Block k into `b`; false with b.error set when the file cannot be read. A block inside a
  // line that started before it holds nothing (begin == end). A mapped block's pages are
  // given back (the file stays in the page cache) when `b` is read into again, so that the
  // process holds a few blocks of the file, never all of it.
  bool read(std::uint64_t k, FileBlock& b) const;

 private:
  bool read_mapped(std::uint64_t from, std::size_t last, bool last_block, FileBlock& b) const;
  static void set_lines(FileBlock& b, std::size_t size, std::size_t last, std::uint64_t from, bool after_start,
                        bool last_block);
  void release(const FileBlock& b) const;

  // Bytes [from, from + n) of the file into b.buffer[at..]; how many there were (fewer at its end).
  std::optional<std::size_t> read_at(FileBlock& b, std::uint64_t from, std::size_t n, std::size_t at) const;

  int fd_;
  std::string path_;
  std::uint64_t total_bytes_;
  std::size_t block_bytes_;
  std::size_t padding_;
  std::uint64_t data_start_ = 0;
  std::uint64_t count_ = 1;
  char* map_ = nullptr;  // the file, then zero pages (reads past its end see zeros)
  std::size_t map_bytes_ = 0;
};

// Blocks 0..count-1 on `workers` threads (this one among them): work(k, state) for each,
// in any order and at once, then take_up(k, state) one at a time in order of k; a take_up
// that returns false stops the blocks not yet begun. A worker never waits for a block's
// turn while there is a block to parse: a parsed block waits in its state (workers + 1 of
// them, their buffers kept from block to block) and whichever worker is free takes it up.
template <class State, class Work, class TakeUp>
void for_each_block_in_order(int workers, std::uint64_t count, Work work, TakeUp take_up) {
  const auto states = static_cast<std::size_t>(std::max(workers, 1)) + (workers > 1 ? 1 : 0);
  std::vector<State> state(states);
  std::vector<State*> free_states;
  for (State& s : state) free_states.push_back(&s);
  std::vector<std::pair<std::uint64_t, State*>> parsed;  // not yet taken up
  std::mutex mutex;
  std::condition_variable changed;
  std::uint64_t next_block = 0;  // all under `mutex`
  std::uint64_t next_turn = 0;   // the block to be taken up next
  bool taking_up = false;
  bool stop = false;  // a block was bad: the rest is not needed
  auto worker = [&] {
    std::unique_lock lock(mutex);
    while (next_turn < count && !stop) {
      const auto ready =
          std::find_if(parsed.begin(), parsed.end(), [&](const auto& p) { return p.first == next_turn; });
      if (!taking_up && ready != parsed.end()) {
        const std::uint64_t k = next_turn;
        State* s = ready->second;
        parsed.erase(ready);
        taking_up = true;
        lock.unlock();
        const bool go_on = take_up(k, *s);
        lock.lock();
        taking_up = false;
        stop = stop || !go_on;
        ++next_turn;
        free_states.push_back(s);
        changed.notify_all();
      } else if (next_block < count && !free_states.empty()) {
        const std::uint64_t k = next_block++;
        State* s = free_states.back();
        free_states.pop_back();
        lock.unlock();
        work(k, *s);
        lock.lock();
        parsed.emplace_back(k, s);
        changed.notify_all();
      } else {
        changed.wait(lock);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < workers; ++k) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

}  // namespace triax::io::detail
