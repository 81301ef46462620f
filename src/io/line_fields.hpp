// Splitting one line of text into fields, shared by the table reader and by `apply`,
// which rewrites lines in place. Internal header.
#pragma once

#include <fast_float/fast_float.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "triax/io/text_table.hpp"

namespace triax::io::detail {

struct Field {
  std::uint32_t begin;  // offsets within the line
  std::uint32_t end;
};

enum class LineKind { data, blank, comment };

inline bool is_space(char c) { return c == ' ' || c == '\t'; }

// Bytes that never occur in a text recording: a sign of a binary file.
inline bool is_binary_byte(unsigned char c) { return (c < 0x09) || (c > 0x0D && c < 0x20) || c == 0x7F; }

inline LineKind classify(std::string_view line) {
  std::size_t i = 0;
  while (i < line.size() && (is_space(line[i]) || line[i] == '\r')) ++i;
  if (i == line.size()) return LineKind::blank;
  return line[i] == '#' ? LineKind::comment : LineKind::data;
}

// Splits `line` (without its '\n'; a trailing '\r' is ignored). Returns the offset of
// the first binary byte, if any, instead of splitting.
inline std::optional<std::uint32_t> split_fields(std::string_view line, Delimiter delimiter,
                                                 std::vector<Field>& fields) {
  fields.clear();
  std::size_t n = line.size();
  if (n > 0 && line[n - 1] == '\r') --n;
  const char* s = line.data();
  if (delimiter == Delimiter::whitespace) {
    std::size_t i = 0;
    while (i < n) {
      while (i < n && is_space(s[i])) ++i;
      if (i == n) break;
      const std::size_t begin = i;
      while (i < n && !is_space(s[i])) {
        if (is_binary_byte(static_cast<unsigned char>(s[i]))) return static_cast<std::uint32_t>(i);
        ++i;
      }
      fields.push_back({static_cast<std::uint32_t>(begin), static_cast<std::uint32_t>(i)});
    }
    return std::nullopt;
  }
  const char sep = delimiter == Delimiter::comma ? ',' : delimiter == Delimiter::semicolon ? ';' : '\t';
  std::size_t i = 0;
  while (true) {
    std::size_t begin = i;
    while (i < n && s[i] != sep) {
      if (is_binary_byte(static_cast<unsigned char>(s[i]))) return static_cast<std::uint32_t>(i);
      ++i;
    }
    std::size_t end = i;
    while (begin < end && is_space(s[begin])) ++begin;
    while (end > begin && is_space(s[end - 1])) --end;
    fields.push_back({static_cast<std::uint32_t>(begin), static_cast<std::uint32_t>(end)});
    if (i >= n) break;
    ++i;  // past the separator
  }
  return std::nullopt;
}

enum class NumberStatus { ok, not_a_number, not_finite };

inline NumberStatus parse_number(const char* begin, const char* end, double& value) {
  if (begin < end && *begin == '+') ++begin;  // from_chars rejects a leading '+'
  if (begin == end) return NumberStatus::not_a_number;
  const auto result = fast_float::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end) return NumberStatus::not_a_number;
  if (!std::isfinite(value)) return NumberStatus::not_finite;
  return NumberStatus::ok;
}

// A token as shown in an error message: quoted, shortened, non-printables escaped.
std::string describe_token(std::string_view token);

std::string_view strip_quotes(std::string_view name);

}  // namespace triax::io::detail
