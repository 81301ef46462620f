// Splitting one line of text into fields, shared by the table reader and by `apply`,
// which rewrites lines in place. Internal header.
#pragma once

#include <fast_float/fast_float.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "triax/io/text_table.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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
  if (begin < end && *begin == '+') {
    ++begin;                                                              // from_chars rejects a leading '+'
    if (begin < end && *begin == '-') return NumberStatus::not_a_number;  // "+-5" is no number
  }
  if (begin == end) return NumberStatus::not_a_number;
  const auto result = fast_float::from_chars(begin, end, value);
  if (result.ec != std::errc() || result.ptr != end) return NumberStatus::not_a_number;
  if (!std::isfinite(value)) return NumberStatus::not_finite;
  return NumberStatus::ok;
}

// The powers of ten a double holds exactly (10^22 is the last): Clinger's fast path
// multiplies or divides by them, rounding once.
inline constexpr double kExactPow10[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                           1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// The common "-12.345e-3" with at most 19 digits and a decimal exponent within +-22,
// converted exactly as fast_float's own fast path does (Clinger: an integer below 2^53
// times or over an exact power of ten rounds once, correctly), without its call and
// generality. Returns nullptr for anything else, which then goes to fast_float.
inline const char* parse_simple_decimal(const char* p, const char* e, double& value) {
  bool negative = false;
  if (p < e && (*p == '-' || *p == '+')) {
    negative = *p == '-';
    ++p;
  }
  std::uint64_t mantissa = 0;
  int digits = 0;
  int exponent = 0;
  auto is_digit = [](char c) { return static_cast<unsigned>(c - '0') < 10u; };
  for (; p < e && is_digit(*p); ++p) {
    if (++digits > 19) return nullptr;
    mantissa = mantissa * 10 + static_cast<unsigned>(*p - '0');
  }
  if (p < e && *p == '.') {
    ++p;
    for (; p < e && is_digit(*p); ++p) {
      if (++digits > 19) return nullptr;
      mantissa = mantissa * 10 + static_cast<unsigned>(*p - '0');
      --exponent;
    }
  }
  if (digits == 0) return nullptr;
  if (p < e && (*p == 'e' || *p == 'E')) {
    ++p;
    bool negative_exponent = false;
    if (p < e && (*p == '-' || *p == '+')) {
      negative_exponent = *p == '-';
      ++p;
    }
    if (p == e || !is_digit(*p)) return nullptr;
    int x = 0;
    for (; p < e && is_digit(*p); ++p) {
      if (x > 1000) return nullptr;
      x = x * 10 + (*p - '0');
    }
    exponent += negative_exponent ? -x : x;
  }
  if (mantissa > (std::uint64_t{1} << 53) || exponent < -22 || exponent > 22) return nullptr;
  double v = static_cast<double>(mantissa);
  v = exponent < 0 ? v / kExactPow10[-exponent] : v * kExactPow10[exponent];
  value = negative ? -v : v;
  return p;
}

// A field known to be [p, e), when it is a plain decimal ("-123.4567", 15 bytes after the
// sign at most): the same double as parse_simple_decimal (Clinger's exact path), without a
// loop over the digits or a branch on the sign, whose exits and coin tosses no predictor
// learns. The sixteen bytes ending at e are read at once (SSE2, which every x86-64 has):
// checked, the digits before the dot moved up over it, summed eight at a time. Needs the
// 16 bytes before e readable (a line not at its buffer's start). False for anything else
// (an exponent, a '+', spaces), which then goes the general way.
#if defined(__SSE2__)
inline bool parse_decimal_field(const char* p, const char* e, double& value) {
  const bool negative = *p == '-';
  const char* s = p + (negative ? 1 : 0);
  const auto length = static_cast<unsigned>(e - s);
  if (length - 1 >= 15u) return false;  // 1..15 bytes: the dot and at most 15 digits fit
  // The field's bytes at the top of the sixteen ending at e.
  const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(e - 16));
  const __m128i shifted = _mm_sub_epi8(bytes, _mm_set1_epi8(static_cast<char>('0' + 128)));
  const auto digit_mask =
      static_cast<unsigned>(_mm_movemask_epi8(_mm_cmplt_epi8(shifted, _mm_set1_epi8(static_cast<char>(-128 + 10)))));
  const auto dot_mask = static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(bytes, _mm_set1_epi8('.'))));
  const unsigned field = (0xFFFFu << (16 - length)) & 0xFFFFu;
  const unsigned dots = dot_mask & field;
  // Digits and at most one dot, at least one digit.
  if ((((digit_mask | dots) & field) != field) | ((dots & (dots - 1)) != 0) | ((digit_mask & field) == 0)) return false;
  // The digits before the dot move up a byte, over it; below the field, zeros.
  const __m128i index = _mm_setr_epi8(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const int dot = dots != 0 ? std::countr_zero(dots) : 0;  // no dot: nothing moves
  const __m128i below_dot = _mm_cmplt_epi8(index, _mm_set1_epi8(static_cast<char>(dot)));
  const __m128i in_field = _mm_cmpgt_epi8(index, _mm_set1_epi8(static_cast<char>(15 - static_cast<int>(length))));
  const __m128i kept = _mm_and_si128(bytes, in_field);
  const __m128i at_dot = _mm_cmpeq_epi8(index, _mm_set1_epi8(static_cast<char>(dots != 0 ? dot : -1)));
  const __m128i moved = _mm_or_si128(_mm_slli_si128(_mm_and_si128(kept, below_dot), 1),
                                     _mm_andnot_si128(_mm_or_si128(below_dot, at_dot), kept));
  const __m128i digits = _mm_and_si128(moved, _mm_set1_epi8(0x0F));
  const auto first_eight = static_cast<std::uint64_t>(_mm_cvtsi128_si64(digits));
  const auto last_eight = static_cast<std::uint64_t>(_mm_cvtsi128_si64(_mm_unpackhi_epi64(digits, digits)));
  auto eight = [](std::uint64_t w) {
    w = w * 10 + (w >> 8);
    constexpr std::uint64_t kMask = 0x000000FF000000FFull;
    constexpr std::uint64_t kMul1 = 100 + (1000000ull << 32);
    constexpr std::uint64_t kMul2 = 1 + (10000ull << 32);
    return (((w & kMask) * kMul1) + (((w >> 16) & kMask) * kMul2)) >> 32;
  };
  const std::uint64_t mantissa = eight(first_eight) * 100000000ull + eight(last_eight);
  const unsigned fraction = dots != 0 ? 15 - static_cast<unsigned>(dot) : 0;
  if (mantissa > (std::uint64_t{1} << 53)) return false;
  const double v = static_cast<double>(mantissa) / kExactPow10[fraction];
  value = std::bit_cast<double>(std::bit_cast<std::uint64_t>(v) | (static_cast<std::uint64_t>(negative) << 63));
  return true;
}
#endif

// A token as shown in an error message: quoted, shortened, non-printables escaped.
std::string describe_token(std::string_view token);

std::string_view strip_quotes(std::string_view name);

// The delimiter of a data line: the first of ',', ';', tab found in it, else whitespace.
Delimiter detect_delimiter(std::string_view line);
// A header line's names (quotes stripped); the names a headerless line's fields get:
// "t x y z" for 4 (imu_tk's layout), "x y z" for 3, else "1".."K".
std::vector<std::string> header_names(std::string_view line, const std::vector<Field>& fields);
std::vector<std::string> generated_names(std::size_t fields);

}  // namespace triax::io::detail
