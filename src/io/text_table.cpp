#include "triax/io/text_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <thread>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "byte_source.hpp"
#include "file_blocks.hpp"
#include "huge_pages.hpp"
#include "line_fields.hpp"
#include "wide_line_parser.hpp"

namespace triax::io {
namespace detail {

std::string describe_token(std::string_view token) {
  constexpr std::size_t kMax = 24;
  std::string out = "\"";
  for (std::size_t i = 0; i < token.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(token[i]);
    if (c < 0x20 || c >= 0x7F) {
      out += fmt::format("\\x{:02x}", c);
    } else {
      out += static_cast<char>(c);
    }
  }
  if (token.size() > kMax) out += "...";
  out += "\"";
  return out;
}

std::string_view strip_quotes(std::string_view name) {
  if (name.size() >= 2 && (name.front() == '"' || name.front() == '\'') && name.back() == name.front()) {
    return name.substr(1, name.size() - 2);
  }
  return name;
}

Delimiter detect_delimiter(std::string_view line) {
  if (line.find(',') != std::string_view::npos) return Delimiter::comma;
  if (line.find(';') != std::string_view::npos) return Delimiter::semicolon;
  if (line.find('\t') != std::string_view::npos) return Delimiter::tab;
  return Delimiter::whitespace;
}

std::vector<std::string> header_names(std::string_view line, const std::vector<Field>& fields) {
  std::vector<std::string> names;
  for (const Field& f : fields) names.emplace_back(strip_quotes(line.substr(f.begin, f.end - f.begin)));
  return names;
}

std::vector<std::string> generated_names(std::size_t fields) {
  if (fields == 4) return {"t", "x", "y", "z"};
  if (fields == 3) return {"x", "y", "z"};
  std::vector<std::string> names;
  for (std::size_t c = 0; c < fields; ++c) names.push_back(std::to_string(c + 1));
  return names;
}

}  // namespace detail

namespace {

using detail::Field;
using detail::LineKind;

std::string location(const std::string& path, std::uint64_t line, std::uint64_t column) {
  return fmt::format("{}:{}:{}", path, line, column);
}

std::string binary_error(const std::string& path, std::uint64_t line, std::uint32_t offset, unsigned char byte) {
  return fmt::format("{}: found binary data (byte 0x{:02x}), expected text", location(path, line, offset + 1), byte);
}

// One worker's share of a block: whole lines only.
// Bytes every block buffer has beyond its capacity (room for word-wide reads past the end).
// Lines up to kIndexedBytes are indexed whole, read 16 bytes at a time from their start.
constexpr std::size_t kIndexedBytes = 128;
constexpr std::size_t kPadding = kIndexedBytes;
// After this many lines in a row the wide parser declined, it is tried once every
// kWideRetryLines lines (and again on every line once it takes one).
constexpr std::uint32_t kWideMissesInARow = 16;
constexpr std::uint64_t kWideRetryLines = 256;

struct BlockResult {
  std::vector<BlockColumn> values;  // the first `rows` of each hold the block's (kept sized between blocks)
  std::size_t rows = 0;
  std::uint64_t lines = 0;           // lines consumed, for the next block's numbering
  std::uint64_t bytes = 0;           // bytes parsed
  std::uint64_t first_row_line = 0;  // relative line of the first data row (1-based), 0: none
  std::string_view first_row;        // its text, in the block's buffer
  bool failed = false;
  std::uint64_t error_line = 0;  // relative, 1-based
  std::string error_text;        // message without the location prefix
  std::uint64_t error_column = 0;
};

class BlockParser {
 public:
  BlockParser(const TextFormat& format, const ReadOptions& options, std::size_t expected_fields)
      : format_(format),
        options_(options),
        expected_fields_(expected_fields),
        slot_of_column_(slots_of_columns(options.columns)),
        wanted_(wanted_columns(slot_of_column_)),
        wide_(expected_fields_, separator(), wanted_) {
    for (std::size_t k = 0; k < options.columns.size(); ++k) {
      if (options.columns[k] == options.increasing_column) increasing_slot_ = static_cast<int>(k);
    }
  }

  int increasing_slot() const { return increasing_slot_; }

  // `out` is reused from block to block so its buffers keep their capacity.
  void parse(const char* begin, const char* end, BlockResult& out) const {
    const std::size_t slots = options_.columns.size();
    out.values.resize(slots);
    out.rows = 0;
    out.lines = 0;
    out.first_row_line = 0;
    out.failed = false;
    out.bytes = static_cast<std::uint64_t>(end - begin);
    std::vector<Field> fields;
    fields.reserve(expected_fields_ + 4);
    std::vector<double> row(slots);
    std::vector<double*> column(slots);  // out.values' data, where the rows go
    for (std::size_t k = 0; k < slots; ++k) column[k] = out.values[k].data();
    const detail::WideLineParser* wide = wide_.usable() ? &wide_ : nullptr;
    const char* p = begin;
    std::uint64_t line_no = 0;
    double previous = 0.0;
    bool have_previous = false;
    std::uint32_t wide_misses = 0;  // lines in a row the wide parser declined
    while (p < end) {
      ++line_no;
      // One size check a row, not one a value. Sized at first for rows of 16 bytes (more
      // rows than most files' blocks hold): the columns are not zeroed, so only the pages
      // the block's rows fill are touched, and a block of longer rows never grows them.
      if (slots > 0 && out.rows == out.values[0].size()) {
        for (std::size_t k = 0; k < slots; ++k) {
          out.values[k].resize(std::max<std::size_t>({1024, out.bytes / 16, 2 * out.rows}));
          column[k] = out.values[k].data();
        }
      }
      std::string_view line;
      // Most lines: plain numbers, indexed at once from their first byte, their values stored
      // in place: four fields at a time where the processor has AVX-512, else one at a time
      // (the 16 bytes before each field read with it: not the block's first line).
      // Where the wide parser has declined many lines in a row (numbers with exponents, say),
      // it is tried only now and then: a full attempt costs about what the line's careful
      // parse does.
      std::ptrdiff_t wide_length = -1;
      const bool try_wide = wide && (wide_misses < kWideMissesInARow || line_no % kWideRetryLines == 0);
      if (try_wide && (wide_length = wide->parse(p, end, column.data(), out.rows)) >= 0) {
        wide_misses = 0;
        line = std::string_view(p, static_cast<std::size_t>(wide_length));
        p += line.size() + 1;
      } else if (!wide && p - begin >= 16 && indexed_line(p, end, column.data(), out.rows, line)) {
        p += line.size() + 1;
      } else {
        if (try_wide) ++wide_misses;
        const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
        const char* line_end = nl ? nl : end;
        line = std::string_view(p, static_cast<std::size_t>(line_end - p));
        p = nl ? nl + 1 : end;
        if (detail::classify(line) != LineKind::data) continue;
        // A binary byte in a field not asked for escapes fast_row: the careful path says where.
        if (has_binary_byte(line.data(), line.data() + line.size()) || !fast_row(line, row.data())) {
          if (!careful_row(line, line_no, fields, row.data(), out)) return;
        }
        for (std::size_t k = 0; k < slots; ++k) column[k][out.rows] = row[k];
      }
      if (increasing_slot_ >= 0) {
        const double value = column[static_cast<std::size_t>(increasing_slot_)][out.rows];
        if (have_previous && !(value > previous)) {
          careful_row(line, line_no, fields, row.data(), out);  // for the token's position
          const Field f = fields[static_cast<std::size_t>(options_.increasing_column)];
          fail(out, line_no, f.begin + 1,
               fmt::format("found time {} after {}, expected strictly increasing timestamps",
                           detail::describe_token(line.substr(f.begin, f.end - f.begin)), previous));
          return;
        }
        if (options_.increasing_limit > 0 && !(std::abs(value) <= options_.increasing_limit)) {
          careful_row(line, line_no, fields, row.data(), out);
          const Field f = fields[static_cast<std::size_t>(options_.increasing_column)];
          fail(out, line_no, f.begin + 1,
               fmt::format("found time {}, expected within +-{:g} in the time unit (146 years: a clock in another "
                           "unit, or a jump)",
                           detail::describe_token(line.substr(f.begin, f.end - f.begin)), options_.increasing_limit));
          return;
        }
        previous = value;
        have_previous = true;
      }
      if (out.rows == 0) out.first_row_line = line_no, out.first_row = line;
      ++out.rows;
    }
    out.lines = line_no;
  }

 private:
  // Whether [begin, end) holds a byte of no text (0x00-0x08, 0x0E-0x1F, 0x7F).
  static bool has_binary_byte(const char* begin, const char* end) {
#if defined(__SSE2__)
    if (end - begin >= 16) {
      // Sixteen bytes at a time, the last sixteen overlapping the ones before.
      auto binary = [](const char* at) {
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(at));
        const __m128i control = _mm_cmpeq_epi8(_mm_min_epu8(b, _mm_set1_epi8(0x1F)), b);
        const __m128i shifted = _mm_sub_epi8(b, _mm_set1_epi8(0x09));
        const __m128i space = _mm_cmpeq_epi8(_mm_min_epu8(shifted, _mm_set1_epi8(0x04)), shifted);
        return _mm_or_si128(_mm_andnot_si128(space, control), _mm_cmpeq_epi8(b, _mm_set1_epi8(0x7F)));
      };
      __m128i any = binary(end - 16);
      for (const char* q = begin; end - q > 16; q += 16) any = _mm_or_si128(any, binary(q));
      return _mm_movemask_epi8(any) != 0;
    }
#endif
    for (const char* q = begin; q < end; ++q) {
      if (detail::is_binary_byte(static_cast<unsigned char>(*q))) return true;
    }
    return false;
  }

  // The common case in one pass: every field well formed. Anything unusual (a '+',
  // a wrong field count, a non-number, NaN) returns false for the careful path.
  bool fast_row(std::string_view line, double* row) const {
    if (format_.delimiter != Delimiter::whitespace) return fast_delimited_row(line, row);
    const char* s = line.data();
    const char* e = s + line.size();
    if (e > s && e[-1] == '\r') --e;
    const bool ws = format_.delimiter == Delimiter::whitespace;
    const char sep = format_.delimiter == Delimiter::comma       ? ','
                     : format_.delimiter == Delimiter::semicolon ? ';'
                                                                 : '\t';
    const char* q = s;
    std::size_t column = 0;
    while (true) {
      while (q < e && (*q == ' ' || (*q == '\t' && (ws || sep != '\t')))) ++q;
      if (ws && q == e) break;
      if (column >= expected_fields_) return false;
      const int slot = column < slot_of_column_.size() ? slot_of_column_[column] : -1;
      if (slot >= 0) {
        double value;
        q = parse_value(q, e, value);
        if (!q) return false;
        row[slot] = value;
        while (q < e && (*q == ' ' || (*q == '\t' && sep != '\t'))) ++q;
        if (ws ? (q < e && *q != ' ' && *q != '\t') : (q < e && *q != sep)) return false;
      } else if (ws) {
        while (q < e && *q != ' ' && *q != '\t') ++q;
      } else {
        while (q < e && *q != sep) ++q;  // fields are short: a loop beats memchr's call
      }
      ++column;
      if (!ws) {
        if (q == e) break;
        ++q;  // the separator
      }
    }
    return column == expected_fields_;
  }

  // A finite number at q: past its end, or nullptr.
  static const char* parse_value(const char* q, const char* e, double& value) {
    if (const char* end = detail::parse_simple_decimal(q, e, value)) return end;
    const auto result = fast_float::from_chars(q, e, value);
    if (result.ec != std::errc() || !std::isfinite(value)) return nullptr;
    return result.ptr;
  }

  // The delimited case indexed_line declined (a long line, spaces, an exponent): jump over
  // unwanted fields eight bytes at a time.
  bool fast_delimited_row(std::string_view line, double* row) const {
    const char* q = line.data();
    const char* e = q + line.size();
    if (e > q && e[-1] == '\r') --e;
    const char sep = separator();
    const bool skip_tabs = sep != '\t';
    std::size_t column = 0;  // the field q is in
    for (const auto& [wanted_column, slot] : wanted_) {
      if (wanted_column > column) {
        q = skip_separators(q, e, sep, wanted_column - column);
        if (!q) return false;
        column = wanted_column;
      }
      while (q < e && (*q == ' ' || (*q == '\t' && skip_tabs))) ++q;
      double value;
      q = parse_value(q, e, value);
      if (!q) return false;
      row[slot] = value;
      while (q < e && (*q == ' ' || (*q == '\t' && skip_tabs))) ++q;
      if (q == e) return column + 1 == expected_fields_;
      if (*q != sep) return false;
      ++q;
      ++column;
    }
    // The rest of the line holds the remaining fields: one separator fewer than fields.
    return column < expected_fields_ && count_separators(q, e, sep) + 1 == expected_fields_ - column;
  }

  // The byte that parts two fields (for whitespace, the one space of an indexed line).
  // Each column's slot among `columns` (-1: not read), up to the last one read.
  static std::vector<int> slots_of_columns(const std::vector<int>& columns) {
    int max_col = -1;
    for (int c : columns) max_col = std::max(max_col, c);
    std::vector<int> slot(static_cast<std::size_t>(std::max(max_col + 1, 0)), -1);
    for (std::size_t k = 0; k < columns.size(); ++k) slot[static_cast<std::size_t>(columns[k])] = static_cast<int>(k);
    return slot;
  }
  // The (column, slot) pairs of the columns read, by column.
  static std::vector<std::pair<std::size_t, int>> wanted_columns(const std::vector<int>& slot_of_column) {
    std::vector<std::pair<std::size_t, int>> wanted;
    for (std::size_t c = 0; c < slot_of_column.size(); ++c) {
      if (slot_of_column[c] >= 0) wanted.push_back({c, slot_of_column[c]});
    }
    return wanted;
  }

  char separator() const {
    switch (format_.delimiter) {
      case Delimiter::comma:
        return ',';
      case Delimiter::semicolon:
        return ';';
      case Delimiter::tab:
        return '\t';
      case Delimiter::whitespace:
        break;
    }
    return ' ';
  }

  // The line starting at p when it is plain numbers between single separators, at most
  // kIndexedBytes with its '\n' inside the block: its wanted fields into column[slot][at],
  // the line (without its '\n') into `line`. Every separator's and control byte's place
  // first, sixteen bytes at a time (the first control byte must be the line's end: a '\n',
  // or a "\r\n"); then each wanted field parsed between two separators. No field's parse
  // waits for the one before it to find its end, and no loop exits at a length no predictor
  // knows: the byte loops' mispredicted exits cost more than the numbers did. False (nothing
  // promised about column[.][at]) for anything else: the general path then reads the line,
  // says what is wrong with it or skips it (a comment, a blank line).
  bool indexed_line(const char* p, const char* end, double* const* column, std::size_t at,
                    std::string_view& line) const {
#if defined(__SSE2__)
    static_assert(kIndexedBytes == 128, "two 64-bit masks");
    if (expected_fields_ > kIndexedBytes) return false;
    // Fields apart by whitespace are indexed where one space parts them (any other spacing
    // gives another field count, or an empty field, which the general path then reads).
    const __m128i separator = _mm_set1_epi8(this->separator());
    std::uint64_t separators[2] = {0, 0}, controls[2] = {0, 0};
    for (std::size_t h = 0; h < 2; ++h) {
      for (std::size_t k = 0; k < 4; ++k) {
        const __m128i b = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 64 * h + 16 * k));
        const __m128i is_separator = _mm_cmpeq_epi8(b, separator);
        // 0x00-0x1F and 0x7F, but the separator (a tab).
        const __m128i control =
            _mm_andnot_si128(is_separator, _mm_or_si128(_mm_cmpeq_epi8(_mm_min_epu8(b, _mm_set1_epi8(0x1F)), b),
                                                        _mm_cmpeq_epi8(b, _mm_set1_epi8(0x7F))));
        const auto shift = 16 * k;
        separators[h] |= static_cast<std::uint64_t>(static_cast<unsigned>(_mm_movemask_epi8(is_separator))) << shift;
        controls[h] |= static_cast<std::uint64_t>(static_cast<unsigned>(_mm_movemask_epi8(control))) << shift;
      }
    }
    if ((controls[0] | controls[1]) == 0) return false;  // a longer line
    // The fields end at the first control byte: the line's '\n', or the '\r' before it.
    const auto e =
        static_cast<std::size_t>(controls[0] != 0 ? std::countr_zero(controls[0]) : 64 + std::countr_zero(controls[1]));
    const std::size_t n = detail::indexed_line_end(p, end, e);
    if (n == 0) return false;
    auto below = [](std::size_t bits, std::size_t from) {
      return bits >= from + 64 ? ~std::uint64_t{0} : bits > from ? (std::uint64_t{1} << (bits - from)) - 1 : 0;
    };
    const std::uint64_t in_low = below(e, 0), in_high = below(e, 64);
    std::uint64_t low = separators[0] & in_low, high = separators[1] & in_high;
    // Where each field ends: expected_fields_ - 1 separators, then the line's end. Selects,
    // not branches, from the two masks.
    std::uint32_t ends[kIndexedBytes + 1];
    bool enough = true;
    for (std::size_t c = 0; c + 1 < expected_fields_; ++c) {
      const bool from_low = low != 0;
      const std::uint64_t word = from_low ? low : high;
      enough = enough && word != 0;
      ends[c] = static_cast<std::uint32_t>(std::countr_zero(word | (word == 0 ? 1u : 0u))) + (from_low ? 0u : 64u);
      const std::uint64_t rest = word & (word - 1);
      low = from_low ? rest : low;
      high = from_low ? high : rest;
    }
    if (!enough || (low | high) != 0) return false;  // another field count: the careful path says so
    ends[expected_fields_ - 1] = static_cast<std::uint32_t>(e);
    for (const auto& [wanted_column, slot] : wanted_) {
      const char* field_begin = p + (wanted_column == 0 ? 0 : ends[wanted_column - 1] + 1);
      double value;
      if (!detail::parse_decimal_field(field_begin, p + ends[wanted_column], value)) return false;
      column[slot][at] = value;
    }
    line = std::string_view(p, n);
    return true;
#else
    (void)p, (void)end, (void)column, (void)at, (void)line;
    return false;
#endif
  }

  // Set bytes of a byte_matches() mask, without a popcount instruction (not baseline x86-64).
  static std::size_t count_matches(std::uint64_t m) {
    return static_cast<std::size_t>(((m >> 7) * 0x0101010101010101ull) >> 56);
  }

  // High bit of each byte of `word` that equals `byte`.
  static std::uint64_t byte_matches(std::uint64_t word, char byte) {
    constexpr std::uint64_t kLow7 = 0x7F7F7F7F7F7F7F7Full;
    const std::uint64_t x = word ^ (0x0101010101010101ull * static_cast<unsigned char>(byte));
    return ~(((x & kLow7) + kLow7) | x | kLow7);
  }

  // Just past the n-th separator from q, or nullptr when the line has fewer.
  static const char* skip_separators(const char* q, const char* e, char sep, std::size_t n) {
    if constexpr (std::endian::native == std::endian::little) {
      while (e - q >= 8) {
        std::uint64_t word;
        std::memcpy(&word, q, 8);
        std::uint64_t m = byte_matches(word, sep);
        const std::size_t count = count_matches(m);
        if (count < n) {
          n -= count;
          q += 8;
          continue;
        }
        for (std::size_t k = 1; k < n; ++k) m &= m - 1;
        return q + std::countr_zero(m) / 8 + 1;
      }
    }
    for (; q < e; ++q) {
      if (*q == sep && --n == 0) return q + 1;
    }
    return nullptr;
  }

  static std::size_t count_separators(const char* q, const char* e, char sep) {
    std::size_t count = 0;
    if constexpr (std::endian::native == std::endian::little) {
      for (; e - q >= 8; q += 8) {
        std::uint64_t word;
        std::memcpy(&word, q, 8);
        count += count_matches(byte_matches(word, sep));
      }
    }
    for (; q < e; ++q) count += *q == sep ? 1 : 0;
    return count;
  }

  // Field by field with exact diagnostics; false (and `out` failed) on an error.
  bool careful_row(std::string_view line, std::uint64_t line_no, std::vector<Field>& fields, double* row,
                   BlockResult& out) const {
    if (auto bad = detail::split_fields(line, format_.delimiter, fields)) {
      fail(out, line_no, *bad + 1,
           fmt::format("found binary data (byte 0x{:02x}), expected text", static_cast<unsigned char>(line[*bad])));
      return false;
    }
    if (fields.size() != expected_fields_) {
      const std::uint64_t column =
          fields.size() < expected_fields_ ? line.size() + 1 : fields[expected_fields_].begin + 1;
      fail(out, line_no, column,
           fmt::format("found {} fields, expected {} ({})", fields.size(), expected_fields_,
                       format_.has_header ? fmt::format("as in the header on line {}", format_.header_line)
                                          : std::string("as in the first data row")));
      return false;
    }
    for (std::size_t c = 0; c < slot_of_column_.size(); ++c) {
      const int slot = slot_of_column_[c];
      if (slot < 0) continue;
      const Field f = fields[c];
      double value = 0.0;
      const auto status = detail::parse_number(line.data() + f.begin, line.data() + f.end, value);
      if (status != detail::NumberStatus::ok) {
        const std::string_view token = line.substr(f.begin, f.end - f.begin);
        fail(
            out, line_no, f.begin + 1,
            fmt::format("found {} in column {} ({}), expected {}", detail::describe_token(token), c + 1,
                        format_.names[c], status == detail::NumberStatus::not_finite ? "a finite number" : "a number"));
        return false;
      }
      row[slot] = value;
    }
    return true;
  }

 public:
 private:
  static void fail(BlockResult& out, std::uint64_t line, std::uint64_t column, std::string text) {
    out.failed = true;
    out.error_line = line;
    out.error_column = column;
    out.error_text = std::move(text);
  }

  const TextFormat& format_;
  const ReadOptions& options_;
  std::size_t expected_fields_;
  std::vector<int> slot_of_column_;
  std::vector<std::pair<std::size_t, int>> wanted_;  // (column, slot) by column
  detail::WideLineParser wide_;
  int increasing_slot_ = -1;
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

Expected<FilePtr> open_file(const std::string& path) {
  FilePtr file(std::fopen(path.c_str(), "rb"));
  if (!file) return Error{fmt::format("{}: cannot open: {}", path, std::strerror(errno))};
  return file;
}

}  // namespace

Expected<TextFormat> inspect_text(const std::string& path, std::size_t skip_lines) {
  if (auto file = detail::require_regular_file(path); !file) return file.error();
  auto file = open_file(path);
  if (!file) return file.error();
  std::ifstream in(path, std::ios::binary);
  TextFormat format;
  format.path = path;
  format.skip_lines = skip_lines;
  std::string line;
  std::uint64_t line_no = 0;
  bool any_bytes = false;
  std::vector<Field> fields;
  while (std::getline(in, line)) {
    ++line_no;
    any_bytes = true;
    if (line_no == 1 && line.compare(0, 6, "\x93NUMPY") == 0) {
      return Error{
          fmt::format("{}: a .npy array, where text was expected (the .npy readers are the magnetometer's "
                      "streamed calibration and the Allan deviation)",
                      path)};
    }
    // A log reaches this reader only where a command rewrites text (apply).
    if (line_no == 1) {
      const char* log = line.compare(0, 7, "ULog\x01\x12\x35") == 0 ? "a PX4 ULog"
                        : line.compare(0, 3, "\xA3\x95\x80") == 0   ? "an ArduPilot DataFlash log"
                        : line.compare(0, 12, "#ROSBAG V2.0") == 0  ? "a ROS 1 bag"
                                                                    : nullptr;
      if (log) {
        return (Message{} << fmt::format("{}: {}, where a text recording was expected ", path, log)
                          << mention("io::write_recording", path,
                                     "(a text table is read here); write the stream as a text recording first"))
            .error(ErrorCode::bad_input);
      }
    }
    // A UTF-8 byte order mark is no part of the first line.
    if (line_no == 1 && line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.erase(0, 3);
    // CR alone ends no line here; found inside one, the file uses it throughout.
    if (const auto cr = line.find('\r'); cr != std::string::npos && cr + 1 < line.size()) {
      return Error{fmt::format("{}: the lines end in CR alone (classic Mac OS); expected LF or CR LF line ends",
                               location(path, line_no, cr + 1))};
    }
    if (line_no <= skip_lines) continue;
    if (detail::classify(line) != LineKind::data) continue;
    format.delimiter = detail::detect_delimiter(line);
    if (auto bad = detail::split_fields(line, format.delimiter, fields)) {
      return Error{binary_error(path, line_no, *bad, static_cast<unsigned char>(line[*bad]))};
    }
    bool all_numbers = true;
    std::vector<bool> number(fields.size());
    for (std::size_t c = 0; c < fields.size(); ++c) {
      double value = 0.0;
      number[c] = detail::parse_number(line.data() + fields[c].begin, line.data() + fields[c].end, value) !=
                  detail::NumberStatus::not_a_number;
      all_numbers = all_numbers && number[c];
    }
    if (fields.size() == 2 && !number[0] && number[1]) {
      format.preamble.push_back(line);
      format.skip_lines = line_no;
      continue;
    }
    if (!all_numbers) {
      format.has_header = true;
      format.header_line = line_no;
      format.names = detail::header_names(line, fields);
      for (std::size_t c = 0; c < format.names.size(); ++c) {
        if (format.names[c].empty()) {
          return Error{fmt::format("{}: found an empty header name in column {}, expected a column name",
                                   location(path, line_no, fields[c].begin + 1), c + 1)};
        }
      }
      // The first row against the header: a name too few is a ragged row there, not a
      // sensor's missing columns.
      std::uint64_t row_no = line_no;
      while (std::getline(in, line)) {
        ++row_no;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (detail::classify(line) != LineKind::data) continue;
        if (detail::split_fields(line, format.delimiter, fields)) break;  // binary: the reader says where
        if (fields.size() > format.names.size()) {
          return Error{fmt::format("{}: found {} fields, expected {} (as in the header on line {})",
                                   location(path, row_no, fields[format.names.size()].begin + 1), fields.size(),
                                   format.names.size(), line_no)};
        }
        break;
      }
    } else {
      format.names = detail::generated_names(fields.size());
    }
    return format;
  }
  if (!any_bytes) return Error{fmt::format("{}: the file is empty, expected a header or rows of numbers", path)};
  if (line_no <= skip_lines) {
    return (Message{} << fmt::format("{}: the file has only {} lines, all skipped by ", path, line_no)
                      << mention("LoadOptions::skip_lines", std::to_string(skip_lines)))
        .error(ErrorCode::bad_input);
  }
  if (!format.preamble.empty()) {
    return Error{
        fmt::format("{}: found only {} key,value preamble lines (\"{}\"), expected a header or rows of numbers "
                    "below them",
                    path, format.preamble.size(), format.preamble.front())};
  }
  return Error{fmt::format("{}: found only comments and blank lines, expected rows of numbers", path)};
}

Status ReadOptions::validate() const {
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (columns[k] < 0) return Error{fmt::format("column {}: expected a 0-based column >= 0", columns[k])};
    if (std::find(columns.begin(), columns.begin() + static_cast<std::ptrdiff_t>(k), columns[k]) !=
        columns.begin() + static_cast<std::ptrdiff_t>(k)) {
      return Error{fmt::format("column {} is asked for twice", columns[k])};
    }
  }
  if (increasing_column != -1 && std::find(columns.begin(), columns.end(), increasing_column) == columns.end()) {
    return Error{
        fmt::format("increasing column {}: expected one of the columns read (or -1 for none)", increasing_column)};
  }
  if (!(increasing_limit >= 0) || !std::isfinite(increasing_limit)) {
    return Error{fmt::format("increasing limit {}: expected a finite value >= 0 (0: none)", increasing_limit)};
  }
  if (threads < 0) return Error{fmt::format("{} threads: expected >= 0 (0: as the file's size suits)", threads)};
  return Ok{};
}

namespace {

// Taking up the parsed blocks in file order: an error placed in the file, the time order
// across blocks, the rows stored (in the table, or given to the sink) and the progress.
class TableAssembly {
 public:
  TableAssembly(Table& table, const ReadOptions& options, const BlockParser& parser, std::uint64_t total_bytes,
                std::uint64_t lines_before)
      : table_(table), options_(options), parser_(parser), total_bytes_(total_bytes), lines_done_(lines_before) {}

  // False once the file is known to be bad (failure() says why).
  bool take_up(const detail::FileBlock& block, const BlockResult& part) {
    if (!block.error.empty()) {
      failure_ = Error{block.error};
      return false;
    }
    if (auto s = check(part); !s) {
      failure_ = s.error();
      return false;
    }
    lines_done_ += part.lines;
    const std::size_t offset = table_.rows;
    table_.rows += part.rows;
    if (options_.sink) {
      options_.sink.reserve(table_.rows, std::max(expected_rows_, table_.rows));
      options_.sink.store(part.values, part.rows, offset);
    } else {
      append(part);
    }
    if (options_.progress) options_.progress(block.end_offset, total_bytes_);
    return true;
  }
  const std::optional<Error>& failure() const { return failure_; }

 private:
  Status check(const BlockResult& part) {
    const TextFormat& format = table_.format;
    if (part.failed) {
      return Error{fmt::format("{}: {}", location(format.path, lines_done_ + part.error_line, part.error_column),
                               part.error_text)};
    }
    if (part.rows == 0) return Ok{};
    if (expected_rows_ == 0) {
      // The density of rows in the first block predicts the whole file.
      const double rows_per_byte =
          static_cast<double>(part.rows) / static_cast<double>(std::max<std::uint64_t>(part.bytes, 1));
      expected_rows_ = static_cast<std::size_t>(rows_per_byte * static_cast<double>(total_bytes_) * 1.02) + 16;
      if (!options_.sink) {
        for (auto& v : table_.values) v.reserve(expected_rows_);
      }
    }
    const int slot = parser_.increasing_slot();
    if (slot >= 0) {
      const double first_time = part.values[static_cast<std::size_t>(slot)][0];
      if (have_last_increasing_ && !(first_time > last_increasing_)) {
        // Worded and placed as within a block.
        std::vector<Field> fields;
        detail::split_fields(part.first_row, format.delimiter, fields);
        const Field f = fields[static_cast<std::size_t>(options_.increasing_column)];
        return Error{fmt::format("{}: found time {} after {}, expected strictly increasing timestamps",
                                 location(format.path, lines_done_ + part.first_row_line, f.begin + 1),
                                 detail::describe_token(part.first_row.substr(f.begin, f.end - f.begin)),
                                 last_increasing_)};
      }
      last_increasing_ = part.values[static_cast<std::size_t>(slot)][part.rows - 1];
      have_last_increasing_ = true;
    }
    return Ok{};
  }
  void append(const BlockResult& part) {
    for (std::size_t k = 0; k < part.values.size(); ++k) {
      const auto& v = part.values[k];
      table_.values[k].insert(table_.values[k].end(), v.begin(), v.begin() + static_cast<std::ptrdiff_t>(part.rows));
    }
  }

  Table& table_;
  const ReadOptions& options_;
  const BlockParser& parser_;
  std::uint64_t total_bytes_;
  std::uint64_t lines_done_;  // before the block to be taken up next
  std::size_t expected_rows_ = 0;
  double last_increasing_ = 0.0;
  bool have_last_increasing_ = false;
  std::optional<Error> failure_;
};

// A worker's own: its block's bytes and what it parsed of them.
struct BlockWork {
  detail::FileBlock block;
  BlockResult part;
};

}  // namespace

Expected<Table> read_text_table(const TextFormat& format, const ReadOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  auto opened = open_file(format.path);
  if (!opened) return opened.error();
  std::FILE* file = opened->get();
  std::fseek(file, 0, SEEK_END);
  const auto total_bytes = static_cast<std::uint64_t>(std::max(0L, std::ftell(file)));
  std::fseek(file, 0, SEEK_SET);

  for (int c : options.columns) {
    if (c < 0 || static_cast<std::size_t>(c) >= format.names.size()) {
      return Error{fmt::format("{}: column {} was asked for, but the file has {} columns", format.path, c + 1,
                               format.names.size())};
    }
  }

  Table table;
  table.format = format;
  table.columns = options.columns;
  table.values.assign(options.columns.size(), {});
  const BlockParser parser(format, options, format.names.size());
  const int threads = options.threads > 0 ? options.threads : (std::thread::hardware_concurrency() > 1 ? 2 : 1);

  // Blocks small enough that a file of a few MB still feeds two cores (eight blocks each),
  // and the same however many cores read them: a consumer fed block by block (calibrate
  // mag's calibrator) then gives the same bits on one core as on two. A file under a MB is
  // one block, read, parsed and taken up on this thread.
  constexpr std::size_t kBlock = 4u << 20;
  constexpr std::size_t kParallelMin = 1u << 20;
  const int workers = threads > 1 && total_bytes >= kParallelMin ? threads : 1;
  const std::size_t block_bytes =
      total_bytes >= kParallelMin
          ? static_cast<std::size_t>(std::clamp<std::uint64_t>(total_bytes / 16, 256u << 10, kBlock))
          : kBlock;
  detail::FileBlocks blocks(file, format.path, total_bytes, block_bytes, kPadding);
  // The preamble (and the header with the comments above it) is passed over once.
  const auto preamble = blocks.skip_lines(format.has_header ? format.header_line : format.skip_lines);
  if (!preamble) return preamble.error();

  TableAssembly assembly(table, options, parser, total_bytes, *preamble);
  detail::for_each_block_in_order<BlockWork>(
      workers, blocks.count(),
      [&](std::uint64_t k, BlockWork& w) {
        // A block that cannot be read, or holds no line of its own, is parsed as empty.
        if (!blocks.read(k, w.block)) w.block.begin = w.block.end = 0;
        parser.parse(w.block.data + w.block.begin, w.block.data + w.block.end, w.part);
      },
      [&](std::uint64_t, const BlockWork& w) { return assembly.take_up(w.block, w.part); });
  if (assembly.failure()) return *assembly.failure();
  if (table.rows == 0) {
    if (format.has_header) {
      return Error{fmt::format("{}:{}: found a header but no data rows, expected rows of numbers below it", format.path,
                               format.header_line)};
    }
    return Error{fmt::format("{}: found no data rows, expected rows of numbers", format.path)};
  }
  return table;
}

}  // namespace triax::io
