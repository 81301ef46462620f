// Writing an output file so that a failed run never leaves a broken or half-written
// file behind, nor destroys the one that was there: write to a temporary file beside
// it, then rename over the target.
#pragma once

#include <string>
#include <string_view>

#include "triax/core/expected.hpp"

namespace triax::io {

Status write_file_atomically(const std::string& path, std::string_view contents);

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
  std::string temp_;
  int fd_ = -1;
  bool committed_ = false;
};

}  // namespace triax::io
