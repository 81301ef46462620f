#include "file_blocks.hpp"

#include <fmt/format.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "huge_pages.hpp"
#include "triax/io/file_mapping.hpp"

// Linux 5.14's; older headers lack it (older kernels refuse it: the faults then fill the
// pages as they are read).
#ifndef MADV_POPULATE_READ
#define MADV_POPULATE_READ 22
#endif

namespace triax::io::detail {

FileBlocks::FileBlocks(std::FILE* file, std::string path, std::uint64_t total_bytes, std::size_t block_bytes,
                       std::size_t padding)
    : fd_(fileno(file)),
      path_(std::move(path)),
      total_bytes_(total_bytes),
      block_bytes_(block_bytes),
      padding_(padding) {
  count_ = std::max<std::uint64_t>(1, (total_bytes_ + block_bytes_ - 1) / block_bytes_);
  struct stat st {};
  if (!file_mapping_allowed() || total_bytes_ == 0 || ::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) return;
  if (static_cast<std::uint64_t>(st.st_size) != total_bytes_) return;
  // Zero pages first, the file over their start: what lies past the file's end (the rest
  // of its last page, then the padding and a page more) reads as zeros, as a buffer's padding.
  const auto page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  const std::size_t file_pages = (static_cast<std::size_t>(total_bytes_) + page - 1) / page * page;
  const std::size_t bytes = file_pages + (padding_ + page - 1) / page * page + page;
  void* zeros = ::mmap(nullptr, bytes, PROT_READ, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (zeros == MAP_FAILED) return;
  void* file_part = ::mmap(zeros, static_cast<std::size_t>(total_bytes_), PROT_READ, MAP_PRIVATE | MAP_FIXED, fd_, 0);
  if (file_part == MAP_FAILED) {
    ::munmap(zeros, bytes);
    return;
  }
  map_ = static_cast<char*>(zeros);
  map_bytes_ = bytes;
  set_file_being_mapped(path_.c_str());
}

FileBlocks::~FileBlocks() {
  if (!map_) return;
  ::munmap(map_, map_bytes_);
  set_file_being_mapped(nullptr);
}

std::optional<std::size_t> FileBlocks::read_at(FileBlock& b, std::uint64_t from, std::size_t n, std::size_t at) const {
  // Rounded up to 64 KiB: blocks a byte apart in length (the first has no byte before it)
  // share a buffer instead of moving to a new one, megabytes of fresh pages.
  constexpr std::size_t kRound = 64u << 10;
  if (b.buffer.size() < at + n + padding_) {
    b.buffer.resize((at + n + padding_ + kRound - 1) / kRound * kRound);
    detail::advise_huge_pages(b.buffer.data(), b.buffer.size());
  }
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::pread(fd_, b.buffer.data() + at + got, n - got, static_cast<off_t>(from + got));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      b.error = fmt::format("{}: read error: {}", path_, std::strerror(errno));
      return std::nullopt;
    }
    if (r == 0) break;
    got += static_cast<std::size_t>(r);
  }
  // Word-wide reads past the bytes (at most the padding) see zeros, not an earlier block's.
  std::memset(b.buffer.data() + at + got, 0, std::min(padding_, b.buffer.size() - (at + got)));
  return got;
}

Expected<std::uint64_t> FileBlocks::skip_lines(std::uint64_t lines) {
  FileBlock head;
  std::size_t size = 0;
  std::size_t at = 0;
  bool ended = false;
  auto more = [&] {
    const auto got = read_at(head, size, std::max<std::size_t>(size, 64u << 10), size);
    if (!got) return false;
    ended = *got == 0;
    size += *got;
    return true;
  };
  if (!more()) return Error{head.error};
  if (size >= 3 && std::memcmp(head.buffer.data(), "\xEF\xBB\xBF", 3) == 0) at = 3;
  std::uint64_t passed = 0;
  while (passed < lines && !ended) {
    const void* nl = std::memchr(head.buffer.data() + at, '\n', size - at);
    if (!nl) {
      if (!more()) return Error{head.error};
      if (ended) at = size;
      continue;
    }
    at = static_cast<std::size_t>(static_cast<const char*>(nl) - head.buffer.data()) + 1;
    ++passed;
  }
  data_start_ = at;
  count_ =
      std::max<std::uint64_t>(1, (std::max(total_bytes_, data_start_) - data_start_ + block_bytes_ - 1) / block_bytes_);
  return passed;
}

// The block's lines in b.data[0, size) (from the byte before the block, when `after_start`,
// to the file's end or past the line end after its last byte): the first line starting in
// it (at its first byte, or after a '\n'), to the end of the line its last byte is in (the
// file's end for the last block). None (begin == end) inside one line that started before.
void FileBlocks::set_lines(FileBlock& b, std::size_t size, std::size_t last, std::uint64_t from, bool after_start,
                           bool last_block) {
  const char* data = b.data;
  std::size_t begin = 0;
  if (after_start) {
    const void* nl = std::memchr(data, '\n', std::min(last + 1, size));
    if (!nl) return;
    begin = static_cast<std::size_t>(static_cast<const char*>(nl) - data) + 1;
    if (begin > last) return;
  }
  std::size_t end = size;
  if (!last_block && last < size) {
    if (const void* nl = std::memchr(data + last, '\n', size - last)) {
      end = static_cast<std::size_t>(static_cast<const char*>(nl) - data) + 1;
    }
  }
  b.begin = begin;
  b.end = std::max(begin, end);
  b.end_offset = from + end;
}

bool FileBlocks::read(std::uint64_t k, FileBlock& b) const {
  if (map_) release(b);  // the block b held before
  b.begin = b.end = 0;
  b.data = b.buffer.data();
  const std::uint64_t first = data_start_ + k * block_bytes_;
  const bool last_block = k + 1 == count_;
  // From the byte before, where the block's first byte may not start a line.
  const std::uint64_t from = first > data_start_ ? first - 1 : first;
  const auto last = static_cast<std::size_t>(first - from) + block_bytes_ - 1;  // the block's last byte
  b.end_offset = from;                                                          // a block holding no line of its own
  if (map_) return read_mapped(from, last, last_block, b);
  std::size_t size = 0;
  std::size_t want = last + 1 + (64u << 10);
  // A small file needs no large buffer: one byte more than it has tells its end.
  if (total_bytes_ > from) want = static_cast<std::size_t>(std::min<std::uint64_t>(want, total_bytes_ - from + 1));
  while (true) {
    const auto got = read_at(b, from + size, want, size);
    if (!got) return false;
    size += *got;
    if (*got < want) break;  // the end of the file (the last block reads to it, however it grew)
    if (!last_block && size > last && std::memchr(b.buffer.data() + last, '\n', size - last)) break;
    want = size;  // a long line: read as much again
  }
  b.data = b.buffer.data();
  set_lines(b, size, last, from, first > data_start_, last_block);
  return true;
}

bool FileBlocks::read_mapped(std::uint64_t from, std::size_t last, bool last_block, FileBlock& b) const {
  const auto file_end = static_cast<std::size_t>(total_bytes_);
  const auto at = static_cast<std::size_t>(from);
  b.data = map_ + at;
  if (at >= file_end) return true;
  set_lines(b, file_end - at, last, from, from > data_start_, last_block);
  if (b.end <= b.begin) return true;
  const char* data = b.data;
  // The block's page table entries at once, not a fault every 16 pages (where the kernel
  // has MADV_POPULATE_READ; else the faults).
  const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  const auto start = reinterpret_cast<std::uintptr_t>(data + b.begin) & ~(page - 1);
  ::madvise(reinterpret_cast<void*>(start), reinterpret_cast<std::uintptr_t>(data + b.end) - start, MADV_POPULATE_READ);
  return true;
}

void FileBlocks::release(const FileBlock& b) const {
  if (!b.data || b.end <= b.begin) return;
  // The whole pages of the block's lines: another block's share of a page it ends in stays.
  const auto page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
  const auto start = (reinterpret_cast<std::uintptr_t>(b.data + b.begin) + page - 1) & ~(page - 1);
  const auto stop = reinterpret_cast<std::uintptr_t>(b.data + b.end) & ~(page - 1);
  if (stop > start) ::madvise(reinterpret_cast<void*>(start), stop - start, MADV_DONTNEED);
}

}  // namespace triax::io::detail
