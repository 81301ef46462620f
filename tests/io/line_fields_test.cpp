// The reader's own decimal fast path must give exactly fast_float's double, bit for bit.
#include "io/line_fields.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstring>

#include "triax/sim/random.hpp"

namespace triax::io::detail {
namespace {

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

TEST(LineFields, SimpleDecimalMatchesFastFloatBitForBit) {
  sim::Random rng(17);
  int fast = 0;
  for (int i = 0; i < 200000; ++i) {
    const double magnitude = std::pow(10.0, rng.uniform(-12, 12));
    const double v = (rng.uniform() < 0.5 ? -1 : 1) * magnitude * rng.uniform();
    const int digits = 1 + static_cast<int>(rng.uniform() * 17);
    const std::string text = i % 3 == 0   ? fmt::format("{:.{}e}", v, digits)
                             : i % 3 == 1 ? fmt::format("{:.{}g}", v, digits)
                                          : fmt::format("{:.{}f}", v, digits % 9);
    const char* b = text.data();
    const char* e = b + text.size();
    double ours = 0, reference = 0;
    const auto ref = fast_float::from_chars(b, e, reference);
    ASSERT_EQ(ref.ptr, e) << text;
    if (const char* end = parse_simple_decimal(b, e, ours)) {
      ++fast;
      ASSERT_EQ(end, e) << text;
      ASSERT_EQ(bits(ours), bits(reference)) << text;
    }
  }
  EXPECT_GT(fast, 100000) << "the fast path covers the common forms";
}

// Digits are read eight at a time where the line has eight bytes left: a number followed by
// more of the line (a separator, another field, spaces, a line end) must stop where it ends.
TEST(LineFields, SimpleDecimalStopsAtTheNumbersEndWithinALine) {
  sim::Random rng(23);
  const char* tails[] = {",1.25e3,7", " 12345678", "\t-0.5", ";9", "\r\n123456789", ",", "\n", " "};
  for (int i = 0; i < 100000; ++i) {
    // At most 15 significant digits, so every one is within the fast path's exact range.
    const double v = (rng.uniform() < 0.5 ? -1 : 1) * std::pow(10.0, rng.uniform(-8, 5)) * rng.uniform();
    const int digits = 1 + static_cast<int>(rng.uniform() * 12);
    const std::string number = i % 2 ? fmt::format("{:.{}g}", v, digits) : fmt::format("{:.{}f}", v, digits % 10);
    const std::string tail = tails[i % 8];
    const std::string text = number + tail;
    const char* b = text.data();
    double ours = 0, reference = 0;
    const auto ref = fast_float::from_chars(b, b + number.size(), reference);
    ASSERT_EQ(ref.ptr, b + number.size()) << number;
    const char* end = parse_simple_decimal(b, b + text.size(), ours);
    ASSERT_NE(end, nullptr) << "[" << text << "]";
    ASSERT_EQ(end, b + number.size()) << text;
    ASSERT_EQ(bits(ours), bits(reference)) << text;
  }
}

TEST(LineFields, SimpleDecimalDeclinesWhatItCannotDoExactly) {
  double v;
  for (const char* text : {"1e23", "12345678901234567890", "9007199254740993", "nan", "inf", ".", "-", "1e", "e5"}) {
    const char* end = parse_simple_decimal(text, text + std::strlen(text), v);
    EXPECT_EQ(end, nullptr) << text;
  }
  const char* t = "-0.25e+1,";
  EXPECT_EQ(parse_simple_decimal(t, t + 9, v), t + 8);
  EXPECT_EQ(v, -2.5);
}

// The field parser is given the field's bounds and reads the sixteen bytes before its end
// (in a line, the fields and separators before it): whatever they hold, digits and dots
// included, it must give fast_float's double or decline.
TEST(LineFields, DecimalFieldMatchesFastFloatWhateverFollows) {
  sim::Random rng(29);
  int fast = 0;
  for (int i = 0; i < 300000; ++i) {
    const double magnitude = std::pow(10.0, rng.uniform(-12, 12));
    const double v = (rng.uniform() < 0.5 ? -1 : 1) * magnitude * rng.uniform();
    const int digits = 1 + static_cast<int>(rng.uniform() * 17);
    const std::string number = i % 3 == 0   ? fmt::format("{:.{}e}", v, digits % 12)
                               : i % 3 == 1 ? fmt::format("{:.{}g}", v, digits)
                                            : fmt::format("{:.{}f}", v, digits % 9);
    const std::string before = i % 2 ? "99.9,8.88,777.7," : "1234567890.12345";
    const std::string buffer = before + number + ",1.25e3,7";
    const char* b = buffer.data() + before.size();
    const char* e = b + number.size();
    double ours = 0, reference = 0;
    const auto ref = fast_float::from_chars(b, e, reference);
    ASSERT_EQ(ref.ptr, e) << number;
    // What it must take: no exponent, 15 bytes after the sign (so under 2^53).
    const std::string body = number.substr(number[0] == '-' ? 1 : 0);
    const bool plain = body.find('e') == std::string::npos && body.size() <= 15;
    if (!parse_decimal_field(b, e, ours)) {
      ASSERT_FALSE(plain) << "declined " << number;
      continue;
    }
    ++fast;
    ASSERT_EQ(bits(ours), bits(reference)) << number;
  }
  EXPECT_GT(fast, 100000);
}

TEST(LineFields, DecimalFieldDeclinesWhatItCannotDoExactly) {
  double v;
  for (const char* text : {"1e23", "12345678901234567", "9007199254740993", "1234567890123456", "nan", "inf", ".", "-",
                           "", "1e", "e5", "+1", "1.2.3", "--1", "1e5", "0.12345678901234567", " 1", "1 ", "1,5"}) {
    const std::string padded = "5555555555555555" + std::string(text);
    const char* b = padded.data() + 16;
    EXPECT_FALSE(parse_decimal_field(b, b + std::strlen(text), v)) << text;
  }
  for (const auto& [text, expected] :
       std::vector<std::pair<std::string, double>>{{"-0.25", -0.25},
                                                   {"5.", 5.0},
                                                   {".5", 0.5},
                                                   {"-0", -0.0},
                                                   {"1234567.1234567", 1234567.1234567},
                                                   {"123456789012345", 123456789012345.0},
                                                   {"0.0000000000001", 1e-13},
                                                   {"-93.56935", -93.56935}}) {
    const std::string padded = "5555555555555555" + text;
    ASSERT_TRUE(parse_decimal_field(padded.data() + 16, padded.data() + padded.size(), v)) << "[" << text << "]";
    EXPECT_EQ(bits(v), bits(expected)) << text;
  }
}

}  // namespace
}  // namespace triax::io::detail
