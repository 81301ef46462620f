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

// An indexed line at p whose first control byte is at e (its separators found with it): the
// place of its '\n' (at e, or after a '\r' there), or 0 where the indexed paths leave it to
// the careful one: a control byte that is no line end (binary), a blank line, a '\n' not
// before `end` (the next block's), a comment or a line starting with a space.
inline std::size_t indexed_line_end(const char* p, const char* end, std::size_t e) {
  const std::size_t n = p[e] == '\r' ? e + 1 : e;
  if (e == 0 || p[n] != '\n' || p + n >= end) return 0;
  if (*p == '#' || *p == ' ') return 0;
  return n;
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

// Sixteen-byte masks from one table: FF in the last k or the first k of sixteen bytes (k in
// 0..16), one load where a broadcast and a compare would be four instructions.
alignas(16) inline constexpr unsigned char kByteMasks[48] = {
    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,
    0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF,
    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0};

// A field known to be [p, e), when it is a plain decimal ("-123.4567", 15 bytes after the
// sign at most): the same double as parse_simple_decimal (Clinger's exact path), without a
// loop over the digits or a branch on the sign, whose exits and coin tosses no predictor
// learns. The sixteen bytes ending at e are read at once (SSE2, which every x86-64 has):
// checked, the digits before the dot moved up over it, then joined two, four and eight at a
// time by multiply-adds of 16-bit pairs. Needs the 16 bytes before e readable (a line not at
// its buffer's start). False for anything else (an exponent, a '+', spaces), which then goes
// the general way.
#if defined(__SSE2__)
inline bool parse_decimal_field(const char* p, const char* e, double& value) {
  const bool negative = *p == '-';
  const char* s = p + (negative ? 1 : 0);
  const auto length = static_cast<unsigned>(e - s);
  if (length - 1 >= 15u) return false;  // 1..15 bytes: the dot and at most 15 digits fit
  auto mask = [](unsigned offset) { return _mm_loadu_si128(reinterpret_cast<const __m128i*>(kByteMasks + offset)); };
  const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(e - 16));
  const __m128i in_field = mask(length);  // the last `length` bytes
  const __m128i d = _mm_sub_epi8(bytes, _mm_set1_epi8('0'));
  const __m128i is_digit = _mm_cmpeq_epi8(_mm_min_epu8(d, _mm_set1_epi8(9)), d);
  const __m128i is_dot = _mm_cmpeq_epi8(bytes, _mm_set1_epi8('.'));
  const auto field = static_cast<unsigned>(_mm_movemask_epi8(in_field));
  const auto digits = static_cast<unsigned>(_mm_movemask_epi8(is_digit)) & field;
  const auto dots = static_cast<unsigned>(_mm_movemask_epi8(is_dot)) & field;
  // Digits and at most one dot, at least one digit.
  if (((digits | dots) != field) | ((dots & (dots - 1)) != 0) | (digits == 0)) return false;
  // The digits' values (the dot's and those below the field zero), those before the dot
  // moved up a byte over it.
  const unsigned dot = dots != 0 ? static_cast<unsigned>(std::countr_zero(dots)) : 0;  // no dot: nothing moves
  const __m128i values = _mm_andnot_si128(is_dot, _mm_and_si128(d, in_field));
  const __m128i before_dot = mask(32 - dot);  // the first `dot` bytes
  const __m128i moved =
      _mm_or_si128(_mm_slli_si128(_mm_and_si128(values, before_dot), 1), _mm_andnot_si128(before_dot, values));
  // 16 digits -> 8 of two (10 a + b) -> 4 of four (100 a + b) -> 2 of eight (10^4 a + b).
  const __m128i zero = _mm_setzero_si128();
  const __m128i tens = _mm_set1_epi32(0x0001000A);
  const __m128i two = _mm_packs_epi32(_mm_madd_epi16(_mm_unpacklo_epi8(moved, zero), tens),
                                      _mm_madd_epi16(_mm_unpackhi_epi8(moved, zero), tens));
  const __m128i four = _mm_madd_epi16(two, _mm_set1_epi32(0x00010064));
  const __m128i eight = _mm_madd_epi16(_mm_packs_epi32(four, four), _mm_set1_epi32(0x00012710));
  const auto halves = static_cast<std::uint64_t>(_mm_cvtsi128_si64(eight));
  const std::uint64_t mantissa = (halves & 0xFFFFFFFFu) * 100000000u + (halves >> 32);  // below 10^15 < 2^53
  const unsigned fraction = dots != 0 ? 15 - dot : 0;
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
