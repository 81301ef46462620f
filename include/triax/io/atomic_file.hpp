// Writing an output file so that a failed run never leaves a broken or half-written
// file behind, nor destroys the one that was there: write to a temporary file beside
// it, then rename over the target (keeping the target's permissions).
//
// What is not a regular file is written through, never replaced: a symlink's target (atomically
// when that is a regular file), a FIFO or a device as it is, and "-" is standard output.
#pragma once

#include <string>
#include <string_view>

#include "triax/core/expected.hpp"

namespace triax::io {

Status write_file_atomically(const std::string& path, std::string_view contents);

// The descriptor "-" writes to (standard output unless a front end moved it, so that its
// own messages can use standard output's place).
void set_standard_output_fd(int fd);

// For large outputs written in pieces; commit() renames, the destructor cleans up.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  Status open();
  Status write(std::string_view bytes);
  Status commit();

 private:
  std::string path_;
  std::string target_;  // where the bytes go: path_, or a symlink's target
  std::string temp_;
  int fd_ = -1;
  bool direct_ = false;  // written in place (standard output, a FIFO, a device)
  bool committed_ = false;
};

}  // namespace triax::io
