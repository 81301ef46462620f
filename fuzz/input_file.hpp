// The readers take a path: each input is written to one file of the process's own.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace triax::fuzz {

inline const std::string& input_path(const char* suffix) {
  static const std::string path = "/tmp/triax-fuzz-" + std::to_string(::getpid()) + suffix;
  return path;
}

inline const std::string& write_input(const std::uint8_t* data, std::size_t size, const char* suffix) {
  const std::string& path = input_path(suffix);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f) {
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

}  // namespace triax::fuzz
