#include "triax/io/npy.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>

#include "byte_source.hpp"

namespace triax::io {
namespace {

std::string dict_value(const std::string& dict, const std::string& key) {
  const auto k = dict.find("'" + key + "'");
  if (k == std::string::npos) return {};
  auto colon = dict.find(':', k);
  if (colon == std::string::npos) return {};
  auto start = dict.find_first_not_of(' ', colon + 1);
  if (start == std::string::npos) return {};
  if (dict[start] == '(') return dict.substr(start, dict.find(')', start) - start + 1);
  if (dict[start] == '\'') return dict.substr(start + 1, dict.find('\'', start + 1) - start - 1);
  return dict.substr(start, dict.find_first_of(",}", start) - start);
}

}  // namespace

bool is_npy_path(const std::string& path) { return path.size() > 4 && path.compare(path.size() - 4, 4, ".npy") == 0; }

Expected<NpyHeader> inspect_npy(const std::string& path) {
  if (auto file = detail::require_regular_file(path); !file) return file.error();
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{fmt::format("{}: cannot open: {}", path, std::strerror(errno))};
  char magic[8] = {};
  in.read(magic, 8);
  if (in.gcount() < 8 || std::memcmp(magic, "\x93NUMPY", 6) != 0) {
    return Error{fmt::format("{}: not a .npy file (no \\x93NUMPY magic at the start)", path)};
  }
  const int major = static_cast<unsigned char>(magic[6]);
  std::uint32_t header_len = 0;
  unsigned char len[4] = {};
  const int len_bytes = major == 1 ? 2 : 4;
  if (major < 1 || major > 3)
    return Error{fmt::format("{}: .npy format version {} is not supported (1-3)", path, major)};
  in.read(reinterpret_cast<char*>(len), len_bytes);
  for (int k = len_bytes - 1; k >= 0; --k) header_len = header_len * 256 + len[k];
  // The header's length against the file's before anything is allocated: a lying length
  // would otherwise cost gigabytes.
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  in.seekg(8 + len_bytes, std::ios::beg);
  if (8 + static_cast<std::uint64_t>(len_bytes) + header_len > file_size) {
    return Error{fmt::format("{}: truncated .npy header: its length field says {} bytes, the file has {} after it",
                             path, header_len, file_size - std::min<std::uint64_t>(file_size, 8 + len_bytes))};
  }
  std::string dict(header_len, '\0');
  in.read(dict.data(), header_len);
  if (static_cast<std::uint32_t>(in.gcount()) != header_len)
    return Error{fmt::format("{}: truncated .npy header", path)};
  NpyHeader h;
  h.path = path;
  h.data_offset = 8 + static_cast<std::uint64_t>(len_bytes) + header_len;
  const std::string descr = dict_value(dict, "descr");
  const bool little = std::endian::native == std::endian::little;
  if ((descr == "<f8" || (descr == "=f8")) && little) {
    h.item_size = 8;
  } else if ((descr == "<f4" || descr == "=f4") && little) {
    h.item_size = 4;
  } else {
    return Error{
        fmt::format("{}: found dtype '{}', expected little-endian float32 or float64 ('<f4', '<f8')", path, descr)};
  }
  h.fortran_order = dict_value(dict, "fortran_order") == "True";
  const std::string shape = dict_value(dict, "shape");
  std::vector<std::size_t> dims;
  for (std::size_t i = 0; i < shape.size();) {
    if (std::isdigit(static_cast<unsigned char>(shape[i]))) {
      std::size_t end = i;
      while (end < shape.size() && std::isdigit(static_cast<unsigned char>(shape[end]))) ++end;
      // No real array has 2^63 rows: more than 18 digits is a broken header, not a number to parse.
      if (end - i > 18) {
        return Error{fmt::format("{}: found shape {}, whose dimension {} is far beyond any file", path, shape,
                                 shape.substr(i, end - i))};
      }
      dims.push_back(static_cast<std::size_t>(std::stoull(shape.substr(i, end - i))));
      i = end;
    } else {
      ++i;
    }
  }
  if (dims.empty() || dims.size() > 2) {
    return Error{fmt::format("{}: found shape {}, expected (N,) or (N, K)", path, shape.empty() ? "?" : shape)};
  }
  h.rows = dims[0];
  h.cols = dims.size() == 2 ? dims[1] : 1;
  if (h.rows == 0 || h.cols == 0) return Error{fmt::format("{}: the array is empty (shape {})", path, shape)};
  const std::uint64_t size = file_size;
  const std::uint64_t have = size > h.data_offset ? size - h.data_offset : 0;
  // rows * cols * item_size without wrapping past 2^64: compared by division.
  const std::uint64_t row_bytes = static_cast<std::uint64_t>(h.cols) * h.item_size;
  if (h.cols > (std::uint64_t{1} << 32) || static_cast<std::uint64_t>(h.rows) > have / row_bytes) {
    return Error{fmt::format("{}: truncated: shape {} needs {} x {} x {} bytes of data, the file has {}", path, shape,
                             h.rows, h.cols, h.item_size, have)};
  }
  return h;
}

NpyColumnReader::Fd::~Fd() {
  if (fd_ >= 0) ::close(fd_);
}

Expected<NpyColumnReader> NpyColumnReader::open(const NpyHeader& header, std::vector<int> columns) {
  for (int c : columns) {
    if (c < 0 || static_cast<std::size_t>(c) >= header.cols) {
      return Error{
          fmt::format("{}: column {} was asked for, but the array has {} columns", header.path, c + 1, header.cols)};
    }
  }
  NpyColumnReader r;
  r.fd_.reset(::open(header.path.c_str(), O_RDONLY | O_CLOEXEC));
  if (r.fd_.get() < 0) return Error{fmt::format("{}: cannot open: {}", header.path, std::strerror(errno))};
  r.header_ = header;
  r.columns_ = std::move(columns);
  return r;
}

namespace {

// Column `column` of `rows` rows `stride` items apart, as doubles; false if any is not finite
// (the caller then finds which, off the hot loop).
// The check runs over the converted column, contiguous, where it vectorises.
template <class T>
bool convert(const unsigned char* raw, std::size_t stride, std::size_t column, std::size_t rows, double* out) {
  for (std::size_t r = 0; r < rows; ++r) {
    T v;
    std::memcpy(&v, raw + (r * stride + column) * sizeof(T), sizeof(T));
    out[r] = static_cast<double>(v);
  }
  bool finite = true;
  for (std::size_t r = 0; r < rows; ++r) finite &= std::abs(out[r]) <= std::numeric_limits<double>::max();
  return finite;
}

}  // namespace

Status NpyColumnReader::read(std::size_t first, std::size_t rows, std::vector<std::vector<double>>& block) {
  const NpyHeader& h = header_;
  const auto item = static_cast<std::size_t>(h.item_size);
  auto read_at = [&](std::uint64_t offset, std::size_t bytes) -> Status {
    raw_.resize(bytes);
    std::size_t got = 0;
    while (got < bytes) {
      const ssize_t n = ::pread(fd_.get(), raw_.data() + got, bytes - got, static_cast<off_t>(offset + got));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return Error{fmt::format("{}: read error at row {}", h.path, first + 1)};
      got += static_cast<std::size_t>(n);
    }
    return Ok{};
  };
  auto column = [&](std::size_t stride, std::size_t k, std::size_t c) -> Status {
    double* out = block[k].data();
    const bool finite = item == 8 ? convert<double>(raw_.data(), stride, c, rows, out)
                                  : convert<float>(raw_.data(), stride, c, rows, out);
    if (finite) return Ok{};
    const std::size_t r =
        static_cast<std::size_t>(std::find_if(out, out + rows, [](double v) { return !std::isfinite(v); }) - out);
    return Error{fmt::format("{}: row {} column {}: found {}, expected a finite number", h.path, first + r + 1,
                             columns_[k] + 1, out[r])};
  };
  block.resize(columns_.size());
  for (auto& b : block) b.resize(rows);
  if (!h.fortran_order) {
    if (auto s = read_at(h.data_offset + first * h.cols * item, rows * h.cols * item); !s) return s;
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      if (auto s = column(h.cols, k, static_cast<std::size_t>(columns_[k])); !s) return s;
    }
    return Ok{};
  }
  for (std::size_t k = 0; k < columns_.size(); ++k) {
    const auto c = static_cast<std::uint64_t>(columns_[k]);
    if (auto s = read_at(h.data_offset + (c * h.rows + first) * item, rows * item); !s) return s;
    if (auto s = column(1, k, 0); !s) return s;
  }
  return Ok{};
}

Status read_npy_columns(const NpyHeader& h, const std::vector<int>& columns, const NpySink& sink,
                        const ProgressCallback& progress) {
  auto reader = NpyColumnReader::open(h, columns);
  if (!reader) return reader.error();
  constexpr std::size_t kRows = 1u << 16;
  std::vector<std::vector<double>> block;
  const std::uint64_t total = static_cast<std::uint64_t>(h.rows) * h.cols * h.item_size;
  for (std::size_t first = 0; first < h.rows; first += kRows) {
    const std::size_t n = std::min(kRows, h.rows - first);
    if (auto s = reader->read(first, n, block); !s) return s;
    sink(block, n, first);
    if (progress) {
      progress(static_cast<std::uint64_t>(first + n) * h.cols * h.item_size, total);
    }
  }
  return Ok{};
}

}  // namespace triax::io

#include "triax/io/atomic_file.hpp"

namespace triax::io {

Status write_npy(const std::string& path, std::size_t rows, std::size_t cols,
                 const std::function<void(std::size_t row, double* out)>& row) {
  std::string dict = fmt::format("{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, {}), }}", rows, cols);
  while ((10 + dict.size() + 1) % 64 != 0) dict += ' ';
  dict += '\n';
  std::string head = "\x93NUMPY";
  head += '\x01';
  head += '\x00';
  head += static_cast<char>(dict.size() & 0xFF);
  head += static_cast<char>((dict.size() >> 8) & 0xFF);
  head += dict;
  AtomicFile file(path);
  if (auto s = file.open(); !s) return s;
  if (auto s = file.write(head); !s) return s;
  std::vector<double> buffer;
  std::vector<double> one(cols);
  for (std::size_t i = 0; i < rows; ++i) {
    row(i, one.data());
    buffer.insert(buffer.end(), one.begin(), one.end());
    if (buffer.size() >= (1u << 17) || i + 1 == rows) {
      if (auto s = file.write({reinterpret_cast<const char*>(buffer.data()), buffer.size() * sizeof(double)}); !s) {
        return s;
      }
      buffer.clear();
    }
  }
  return file.commit();
}

Status NpyTimeCheck::check(const std::vector<double>& t, std::size_t rows, std::size_t first_row) {
  for (std::size_t i = 0; i < rows; ++i) {
    const double v = t[i];
    if (!(std::abs(v) <= limit_)) {
      return (Message{} << fmt::format("{}: row {}: time {:g} is beyond +-{:g}, the clock's range (check ", path_,
                                       first_row + i + 1, v, limit_)
                        << mention("LoadOptions::time_unit") << ")")
          .error(ErrorCode::bad_input);
    }
    if (seen_ && !(v > last_)) {
      return Error{fmt::format("{}: row {}: time {:g} does not increase (the row before: {:g})", path_,
                               first_row + i + 1, v, last_)};
    }
    seen_ = true;
    last_ = v;
  }
  return Ok{};
}

}  // namespace triax::io
