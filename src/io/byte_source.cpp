#include "byte_source.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace triax::io::detail {
namespace {
constexpr std::size_t kBuffer = std::size_t{1} << 20;
}

Status require_regular_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || S_ISREG(st.st_mode)) return Ok{};
  const char* what = S_ISDIR(st.st_mode)    ? "a directory"
                     : S_ISFIFO(st.st_mode) ? "a pipe"
                     : S_ISSOCK(st.st_mode) ? "a socket"
                     : S_ISCHR(st.st_mode)  ? "a character device"
                     : S_ISBLK(st.st_mode)  ? "a block device"
                                            : "not a regular file";
  return Error{fmt::format("{}: {}, where a file was expected: a recording is read more than once (its format, then "
                           "its rows in blocks), which a stream cannot be; save it to a file first",
                           path, what),
               ErrorCode::bad_input};
}

Expected<ByteSource> ByteSource::open(const std::string& path) {
  ByteSource s;
  s.file_.reset(std::fopen(path.c_str(), "rb"));
  if (!s.file_) return Error{fmt::format("{}: cannot open: {}", path, std::strerror(errno))};
  if (std::fseek(s.file_.get(), 0, SEEK_END) != 0) return Error{fmt::format("{}: cannot seek: not a file", path)};
  const long size = std::ftell(s.file_.get());
  if (size < 0) return Error{fmt::format("{}: cannot tell its size", path)};
  s.size_ = static_cast<std::uint64_t>(size);
  std::fseek(s.file_.get(), 0, SEEK_SET);
  // A small file needs no large buffer (the fuzzer opens thousands a second).
  s.buffer_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(kBuffer, s.size_)) + 16);
  return s;
}

bool ByteSource::fill(std::size_t n) {
  if (end_ - begin_ >= n) return true;
  if (n > buffer_.size()) buffer_.resize(n);
  // Keep what is left at the front, then read after it.
  std::memmove(buffer_.data(), buffer_.data() + begin_, end_ - begin_);
  buffer_at_ += begin_;
  end_ -= begin_;
  begin_ = 0;
  while (end_ < n) {
    const std::size_t got = std::fread(buffer_.data() + end_, 1, buffer_.size() - end_, file_.get());
    if (got == 0) return false;
    end_ += got;
  }
  return true;
}

std::optional<std::span<const std::uint8_t>> ByteSource::peek(std::size_t n) {
  if (!fill(n)) return std::nullopt;
  return std::span<const std::uint8_t>(buffer_.data() + begin_, n);
}

std::optional<std::span<const std::uint8_t>> ByteSource::take(std::size_t n) {
  auto bytes = peek(n);
  if (!bytes) return std::nullopt;
  begin_ += n;
  offset_ += n;
  return bytes;
}

bool ByteSource::skip_to(std::uint8_t byte) {
  while (true) {
    if (begin_ == end_ && !fill(1)) return false;
    const std::uint8_t* from = buffer_.data() + begin_;
    const auto* hit = static_cast<const std::uint8_t*>(std::memchr(from, byte, end_ - begin_));
    const std::size_t skipped = hit ? static_cast<std::size_t>(hit - from) : end_ - begin_;
    begin_ += skipped;
    offset_ += skipped;
    if (hit) return true;
  }
}

void ByteSource::seek(std::uint64_t offset) {
  if (offset >= buffer_at_ && offset <= buffer_at_ + end_) {
    begin_ = static_cast<std::size_t>(offset - buffer_at_);
  } else {
    std::fseek(file_.get(), static_cast<long>(offset), SEEK_SET);
    buffer_at_ = offset;
    begin_ = end_ = 0;
  }
  offset_ = offset;
}

}  // namespace triax::io::detail
