#include "output_streams.hpp"

#include <cstdlib>
#include <new>

namespace triax::cli {
namespace {
thread_local std::FILE* captured_out = nullptr;
thread_local std::FILE* captured_err = nullptr;
}  // namespace

std::FILE* out_stream() { return captured_out ? captured_out : stdout; }
std::FILE* err_stream() { return captured_err ? captured_err : stderr; }

CapturedOutput::CapturedOutput()
    : out_(open_memstream(&out_data_, &out_size_)),
      err_(open_memstream(&err_data_, &err_size_)),
      previous_out_(captured_out),
      previous_err_(captured_err) {
  if (!out_ || !err_) throw std::bad_alloc();
  captured_out = out_;
  captured_err = err_;
}

CapturedOutput::~CapturedOutput() {
  captured_out = previous_out_;
  captured_err = previous_err_;
  std::fclose(out_);
  std::fclose(err_);
  std::free(out_data_);
  std::free(err_data_);
}

std::string CapturedOutput::out() {
  std::fflush(out_);
  return {out_data_, out_size_};
}

std::string CapturedOutput::err() {
  std::fflush(err_);
  return {err_data_, err_size_};
}

}  // namespace triax::cli
