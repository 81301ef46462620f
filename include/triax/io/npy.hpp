// NumPy .npy files (format versions 1-3), float32 or float64, shape (N,) or (N, K),
// C or Fortran order, little-endian: long still recordings are kept this way.
// Streamed in blocks; values are checked finite like the text reader's.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/io/text_table.hpp"

namespace triax::io {

struct NpyHeader {
  std::string path;
  int item_size = 8;  // 4 (float32) or 8 (float64)
  bool fortran_order = false;
  std::size_t rows = 0;
  std::size_t cols = 1;
  std::uint64_t data_offset = 0;
};

bool is_npy_path(const std::string& path);
Expected<NpyHeader> inspect_npy(const std::string& path);

// Rows of some columns (0-based) read where asked: a file gone over again, or by parts.
class NpyColumnReader {
 public:
  static Expected<NpyColumnReader> open(const NpyHeader& header, std::vector<int> columns);
  // block[k][r] = column columns[k] of row first + r, for r < rows (rows within the array);
  // a value that is not finite is an error naming its row and column.
  Status read(std::size_t first, std::size_t rows, std::vector<std::vector<double>>& block);

 private:
  // The file, closed with the reader (moved, never copied).
  class Fd {
   public:
    Fd() = default;
    Fd(Fd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
    Fd& operator=(Fd&& other) noexcept {
      std::swap(fd_, other.fd_);
      return *this;
    }
    ~Fd();
    void reset(int fd) {
      Fd next;
      next.fd_ = fd;
      std::swap(fd_, next.fd_);
    }
    int get() const { return fd_; }

   private:
    int fd_ = -1;
  };
  NpyColumnReader() = default;
  NpyHeader header_;
  std::vector<int> columns_;
  Fd fd_;
  std::vector<unsigned char> raw_;
};

// Calls `sink(block, rows, first_row)` with block[k] holding column columns[k] (0-based)
// for consecutive rows, in order.
using NpySink =
    std::function<void(const std::vector<std::vector<double>>& block, std::size_t rows, std::size_t first_row)>;
Status read_npy_columns(const NpyHeader& header, const std::vector<int>& columns, const NpySink& sink,
                        const ProgressCallback& progress = {});

// A time column has no line to blame: its rows are checked, block by block, as the text
// reader checks a time column (strictly increasing, within +-limit), the row named.
class NpyTimeCheck {
 public:
  NpyTimeCheck(std::string path, double limit) : path_(std::move(path)), limit_(limit) {}
  Status check(const std::vector<double>& t, std::size_t rows, std::size_t first_row);

 private:
  std::string path_;
  double limit_;
  bool seen_ = false;
  double last_ = 0;
};

}  // namespace triax::io

namespace triax::io {
// Writes an (rows, cols) float64 C-order array, row by row from `row(i, out)`.
Status write_npy(const std::string& path, std::size_t rows, std::size_t cols,
                 const std::function<void(std::size_t row, double* out)>& row);
}  // namespace triax::io
