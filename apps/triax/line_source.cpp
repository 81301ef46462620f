#include "line_source.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <optional>
#include <thread>

namespace triax::cli {
namespace {

// A line longer than this is no sample (a stream of binary, a lost line end): it is cut
// here and handed on, to be passed over as garbled.
constexpr std::size_t kLongestLine = 64 * 1024;

std::optional<speed_t> speed_of(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 2000000:
      return B2000000;
    default:
      return std::nullopt;
  }
}

// Raw bytes at `baud`, 8N1, no flow control, the modem lines ignored.
Status set_serial(int fd, const std::string& path, speed_t speed, int baud) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) {
    return Error{fmt::format("{}: cannot read its serial settings: {}", path, std::strerror(errno))};
  }
  cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  cfsetispeed(&t, speed);
  cfsetospeed(&t, speed);
  if (tcsetattr(fd, TCSANOW, &t) != 0) {
    return Error{fmt::format("{}: cannot set {} baud: {}", path, baud, std::strerror(errno))};
  }
  tcflush(fd, TCIFLUSH);  // what the port held before is no part of this session
  return Ok{};
}

}  // namespace

Expected<std::unique_ptr<LineSource>> LineSource::open(const std::string& path, int baud) {
  // Checked whatever the input: a wrong flag is wrong before the device is there.
  const auto speed = speed_of(baud);
  if (!speed) {
    return Error{
        fmt::format("--baud {}: expected one of 9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, "
                    "921600, 1000000, 2000000",
                    baud)};
  }
  if (path == "-") {
    return std::unique_ptr<LineSource>(new LineSource(STDIN_FILENO, Kind::standard_input, "standard input"));
  }
  // Non-blocking, so that opening a FIFO does not wait for its writer and a serial port
  // does not wait for its carrier.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return Error{fmt::format("{}: cannot open: {}", path, std::strerror(errno))};
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    return Error{fmt::format("{}: cannot read its kind: {}", path, std::strerror(e))};
  }
  Kind kind = Kind::file;
  if (S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode)) {
    kind = Kind::pipe;
  } else if (S_ISCHR(st.st_mode) && isatty(fd)) {
    kind = Kind::serial;
    if (auto s = set_serial(fd, path, *speed, baud); !s) {
      ::close(fd);
      return s.error();
    }
  } else if (S_ISDIR(st.st_mode)) {
    ::close(fd);
    return Error{
        fmt::format("{}: a directory, expected a serial device, a FIFO, a file or - for standard input", path)};
  } else if (!S_ISREG(st.st_mode) && !S_ISCHR(st.st_mode)) {
    ::close(fd);
    return Error{fmt::format("{}: expected a serial device, a FIFO, a file or - for standard input", path)};
  }
  return std::unique_ptr<LineSource>(new LineSource(fd, kind, path));
}

LineSource::~LineSource() {
  if (fd_ != STDIN_FILENO) ::close(fd_);
}

bool LineSource::take_line(std::string& line) {
  if (skip_lf_ && begin_ < buffer_.size()) {
    skip_lf_ = false;
    if (buffer_[begin_] == '\n') scanned_ = ++begin_;  // the LF of a CR LF cut between reads
  }
  // A line ends at LF, CR LF or CR alone (some boards and terminals send CR only).
  const std::size_t end = buffer_.find_first_of("\r\n", scanned_);
  if (end == std::string::npos) {
    if (buffer_.size() - begin_ < kLongestLine && !(ended_ && begin_ < buffer_.size())) {
      buffer_.erase(0, begin_);  // what is left is the start of the next line
      scanned_ = buffer_.size();
      begin_ = 0;
      return false;
    }
    line.assign(buffer_, begin_);  // too long for a sample, or the last piece of the stream
    buffer_.clear();
    begin_ = scanned_ = 0;
    return true;
  }
  line.assign(buffer_, begin_, end - begin_);
  begin_ = end + 1;
  if (buffer_[end] == '\r') {
    if (begin_ < buffer_.size()) {
      if (buffer_[begin_] == '\n') ++begin_;
    } else {
      skip_lf_ = true;
    }
  }
  scanned_ = begin_;
  return true;
}

LineSource::Got LineSource::next(std::string& line, std::chrono::milliseconds wait) {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  char chunk[16384];
  while (true) {
    if (take_line(line)) return Got::line;
    if (ended_) return Got::end;
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return Got::quiet;
    if (kind_ != Kind::file) {
      pollfd p{fd_, POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(left.count()));
      if (ready < 0 && errno == EINTR) return Got::quiet;
      if (ready == 0) return Got::quiet;
    }
    const ssize_t n = ::read(fd_, chunk, sizeof chunk);
    if (n > 0) {
      buffer_.append(chunk, static_cast<std::size_t>(n));
      bytes_ += static_cast<std::uint64_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) return Got::quiet;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) continue;
    if (n < 0) {
      ended_ = true;  // a device unplugged: what was read is all there is
      continue;
    }
    // Nothing to read. A file's end is the end of what is written so far, and a FIFO
    // with no writer yet has one to come: look again shortly. Else the writer closed.
    if (kind_ == Kind::file || (kind_ == Kind::pipe && bytes_ == 0)) {
      std::this_thread::sleep_for(std::min(left, std::chrono::milliseconds(20)));
      continue;
    }
    ended_ = true;
  }
}

}  // namespace triax::cli
