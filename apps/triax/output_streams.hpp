// Where the commands print: the process's standard output and error, or, for a command run in
// process (the Python module's run_command, one per worker thread), buffers of that thread.
#pragma once

#include <cstdio>
#include <string>

namespace triax::cli {

std::FILE* out_stream();
std::FILE* err_stream();

// While alive, this thread's commands print into two buffers instead of stdout and stderr.
class CapturedOutput {
 public:
  CapturedOutput();
  ~CapturedOutput();
  CapturedOutput(const CapturedOutput&) = delete;
  CapturedOutput& operator=(const CapturedOutput&) = delete;

  std::string out();  // what was printed so far
  std::string err();

 private:
  char* out_data_ = nullptr;
  char* err_data_ = nullptr;
  std::size_t out_size_ = 0;
  std::size_t err_size_ = 0;
  std::FILE* out_ = nullptr;
  std::FILE* err_ = nullptr;
  std::FILE* previous_out_ = nullptr;
  std::FILE* previous_err_ = nullptr;
};

}  // namespace triax::cli
