// A binary file read forward through a buffer, with the offset of every byte known, for the
// log readers: `take(n)` gives the next n bytes in one piece, or nothing where the file ends
// first (a log cut short). Internal header.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "triax/core/expected.hpp"

namespace triax::io::detail {

// Ok for a regular file, and for a path that cannot be stat'ed (its open then says why); an
// error naming what it is for a pipe, a device, a socket or a directory: a recording is read
// more than once (its format, then its rows in blocks), which a stream cannot be.
Status require_regular_file(const std::string& path);

class ByteSource {
 public:
  static Expected<ByteSource> open(const std::string& path);

  std::uint64_t size() const { return size_; }
  std::uint64_t offset() const { return offset_; }
  bool at_end() const { return offset_ >= size_; }
  // The next n bytes, consumed; empty where fewer than n are left (the offset then stays).
  std::optional<std::span<const std::uint8_t>> take(std::size_t n);
  // The next n bytes without consuming them.
  std::optional<std::span<const std::uint8_t>> peek(std::size_t n);
  void seek(std::uint64_t offset);
  // Skips to the next occurrence of `byte` (true), or to the end (false).
  bool skip_to(std::uint8_t byte);

 private:
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  bool fill(std::size_t n);

  std::unique_ptr<std::FILE, Closer> file_;
  std::uint64_t size_ = 0;
  std::uint64_t offset_ = 0;     // of the next byte handed out
  std::uint64_t buffer_at_ = 0;  // file offset of buffer_[0]
  std::vector<std::uint8_t> buffer_;
  std::size_t begin_ = 0, end_ = 0;  // the buffered bytes not yet handed out
};

// Whether the file's first bytes are `magic` (false when it cannot be read, or is no regular file).
template <std::size_t N>
bool file_starts_with(const std::string& path, const std::array<std::uint8_t, N>& magic) {
  // A pipe is not opened: that would wait for its writer, and take the bytes it gives.
  if (!require_regular_file(path)) return false;
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  std::array<std::uint8_t, N> head{};
  const bool ok = std::fread(head.data(), 1, N, f) == N && head == magic;
  std::fclose(f);
  return ok;
}

// Little-endian values from bytes.
template <class T>
T little(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

}  // namespace triax::io::detail
