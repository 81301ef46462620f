#include "triax/io/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace triax::io {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_.empty()) std::remove(temp_.c_str());
}

Status AtomicFile::open() {
  std::vector<char> name(path_.begin(), path_.end());
  const std::string suffix = ".triax-XXXXXX";
  name.insert(name.end(), suffix.begin(), suffix.end());
  name.push_back('\0');
  fd_ = ::mkstemp(name.data());
  if (fd_ < 0) return Error{fmt::format("{}: cannot create a file beside it: {}", path_, std::strerror(errno))};
  temp_ = name.data();
  ::fchmod(fd_, 0644);
  return Ok{};
}

Status AtomicFile::write(std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error{fmt::format("{}: write failed: {}", path_, std::strerror(errno))};
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
  return Ok{};
}

Status AtomicFile::commit() {
  if (::close(fd_) != 0) {
    fd_ = -1;
    return Error{fmt::format("{}: write failed: {}", path_, std::strerror(errno))};
  }
  fd_ = -1;
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
    return Error{fmt::format("{}: cannot replace: {}", path_, std::strerror(errno))};
  }
  committed_ = true;
  return Ok{};
}

Status write_file_atomically(const std::string& path, std::string_view contents) {
  AtomicFile file(path);
  if (auto s = file.open(); !s) return s;
  if (auto s = file.write(contents); !s) return s;
  return file.commit();
}

}  // namespace triax::io
