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

namespace {
int standard_output = STDOUT_FILENO;
}  // namespace

void set_standard_output_fd(int fd) { standard_output = fd; }

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {}

AtomicFile::~AtomicFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_.empty()) std::remove(temp_.c_str());
}

Status AtomicFile::open() {
  if (path_ == "-") {
    fd_ = ::dup(standard_output);
    if (fd_ < 0) return Error{fmt::format("standard output: cannot write: {}", std::strerror(errno))};
    direct_ = true;
    return Ok{};
  }
  target_ = path_;
  struct stat st {};
  if (::lstat(path_.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    // The link stays; what it points to is written.
    if (char* real = ::realpath(path_.c_str(), nullptr)) {
      target_ = real;
      std::free(real);
    } else {
      std::vector<char> link(4096);
      const ssize_t n = ::readlink(path_.c_str(), link.data(), link.size() - 1);
      if (n < 0) return Error{fmt::format("{}: cannot read the link: {}", path_, std::strerror(errno))};
      const std::string to(link.data(), static_cast<std::size_t>(n));
      const auto slash = path_.rfind('/');
      target_ = to.front() == '/' || slash == std::string::npos ? to : path_.substr(0, slash + 1) + to;
    }
  }
  mode_t mode = 0644;
  if (::stat(target_.c_str(), &st) == 0) {
    if (!S_ISREG(st.st_mode)) {
      if (S_ISDIR(st.st_mode)) return Error{fmt::format("{}: is a directory, expected a file to write", path_)};
      fd_ = ::open(target_.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd_ < 0) return Error{fmt::format("{}: cannot open for writing: {}", path_, std::strerror(errno))};
      direct_ = true;
      return Ok{};
    }
    mode = st.st_mode & 07777;
  }
  std::vector<char> name(target_.begin(), target_.end());
  const std::string suffix = ".triax-XXXXXX";
  name.insert(name.end(), suffix.begin(), suffix.end());
  name.push_back('\0');
  fd_ = ::mkstemp(name.data());
  if (fd_ < 0) return Error{fmt::format("{}: cannot create a file beside it: {}", path_, std::strerror(errno))};
  temp_ = name.data();
  ::fchmod(fd_, mode);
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
  if (direct_) {
    committed_ = true;
    return Ok{};
  }
  if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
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
