// Reading numeric tables from CSV, TSV and whitespace-separated text.
//
// `inspect_text` looks at the top of a file to learn its delimiter and header;
// `read_text_table` then streams the whole file in blocks (never slurping it),
// parsing only the wanted columns with fast_float and checking every row. Any
// malformed input is an Error "FILE:LINE:COLUMN: found ..., expected ...".
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/core/unset_allocator.hpp"

namespace triax::io {

enum class Delimiter { comma, semicolon, tab, whitespace };

struct TextFormat {
  std::string path;
  Delimiter delimiter = Delimiter::whitespace;
  bool has_header = false;
  std::vector<std::string> names;  // header names, or generated ones (see inspect_text)
  std::size_t skip_lines = 0;      // preamble lines ignored before anything else
  std::size_t header_line = 0;     // 1-based line of the header (0: none)
  // `key,value` lines before the header or the first row (a logger's "Fs,50.00"), passed over
  // as a preamble: 2 fields, a name and a number. skip_lines then ends after the last.
  std::vector<std::string> preamble;
};

// Called now and then while reading; never from more than one thread at a time.
using ProgressCallback = std::function<void(std::uint64_t bytes_done, std::uint64_t bytes_total)>;

// One column of a block's values, as parsed.
using BlockColumn = UnsetVector<double>;

// Receives the values block by block instead of Table::values (which then stays
// empty), so the caller builds its own layout without a second copy. The blocks come in
// file order, one at a time (from whichever reading thread parsed them): `reserve` with
// the rows stored so far plus the block's and an estimate of the whole file's, then
// `store` writes rows [offset, offset + rows) (block[k] holds column columns[k]; only its
// first `rows` values are the block's).
struct BlockSink {
  std::function<void(std::size_t rows_needed, std::size_t expected_rows)> reserve;
  std::function<void(const std::vector<BlockColumn>& block, std::size_t rows, std::size_t offset)> store;
  explicit operator bool() const { return static_cast<bool>(store); }
};

struct ReadOptions {
  std::vector<int> columns;     // 0-based columns to parse as numbers; the rest are only counted
  int increasing_column = -1;   // a column (among `columns`) whose values must strictly increase
  double increasing_limit = 0;  // > 0: and stay within +-this (a clock's range), else an error at the line
  int threads = 0;              // 0: both cores for large files, one otherwise
  ProgressCallback progress;
  BlockSink sink;

  Status validate() const;
};

struct Table {
  TextFormat format;
  std::vector<int> columns;                 // as in ReadOptions
  std::vector<std::vector<double>> values;  // values[k] holds column columns[k]
  std::size_t rows = 0;
};

// Reads up to the first data line. Headerless files get generated names: "t x y z"
// for 4 columns (imu_tk's layout), "x y z" for 3, else "1".."K".
Expected<TextFormat> inspect_text(const std::string& path, std::size_t skip_lines = 0);

Expected<Table> read_text_table(const TextFormat& format, const ReadOptions& options);

}  // namespace triax::io
