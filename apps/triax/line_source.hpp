// Where `triax live` reads its lines: a serial device (set raw, at the baud rate asked),
// a FIFO or pipe (until its writer closes it), a regular file still being written (followed
// as `tail -f` follows it: its end is only the end of what is written so far), or standard
// input ("-"). Lines come out as they complete, ended by LF, CR LF or CR alone; the last,
// unterminated one when the stream ends.
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "triax/core/expected.hpp"

namespace triax::cli {

class LineSource {
 public:
  enum class Kind { serial, pipe, file, standard_input };
  enum class Got { line, quiet, end };  // quiet: nothing within the wait

  static Expected<std::unique_ptr<LineSource>> open(const std::string& path, int baud);
  ~LineSource();
  LineSource(const LineSource&) = delete;
  LineSource& operator=(const LineSource&) = delete;

  // The next line (without '\n'), waiting at most `wait`; a signal ends the wait early
  // (quiet), so that the caller can look at its flags.
  Got next(std::string& line, std::chrono::milliseconds wait);
  Kind kind() const { return kind_; }
  const std::string& name() const { return name_; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  LineSource(int fd, Kind kind, std::string name) : fd_(fd), kind_(kind), name_(std::move(name)) {}
  bool take_line(std::string& line);

  int fd_;
  Kind kind_;
  std::string name_;
  std::string buffer_;
  std::size_t begin_ = 0;    // where the next line starts in buffer_
  std::size_t scanned_ = 0;  // buffer_ up to here holds no line end after begin_
  bool skip_lf_ = false;     // a CR ended the last line at the buffer's end: a LF next is its
  std::uint64_t bytes_ = 0;
  bool ended_ = false;
};

}  // namespace triax::cli
