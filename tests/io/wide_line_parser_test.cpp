// The AVX-512 line parser must take exactly the lines of plain decimals it promises to take,
// and give fast_float's doubles for them, bit for bit; anything else it leaves to the careful
// path. Lines are drawn at random from what files hold and what they should not.
#include "io/wide_line_parser.hpp"

#include <fast_float/fast_float.h>
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <string>
#include <vector>

#include "triax/sim/random.hpp"

namespace triax::io::detail {
namespace {

// A field as files write it, now and then one that is no plain decimal.
std::string random_field(sim::Random& rng) {
  const double u = rng.uniform();
  const double v = (rng.uniform() < 0.5 ? -1 : 1) * std::pow(10.0, rng.uniform(-9, 9)) * rng.uniform();
  const int digits = 1 + static_cast<int>(rng.uniform() * 17);
  if (u < 0.35) return fmt::format("{:.{}g}", v, digits);
  if (u < 0.6) return fmt::format("{:.{}f}", v, digits % 12);
  if (u < 0.7) return fmt::format("{}", static_cast<long long>(v));
  if (u < 0.75) return fmt::format("{:.{}e}", v, digits % 8);
  const char* odd[] = {"",
                       "-",
                       ".",
                       "-.",
                       "5.",
                       ".5",
                       "-0",
                       "+1",
                       "1.2.3",
                       "--1",
                       " 1",
                       "1 ",
                       "nan",
                       "inf",
                       "1e5",
                       "0x1p3",
                       "-0.0",
                       "1,5",
                       "#1",
                       "12345678901234567",
                       "123456789012345",
                       "-123456789012345",
                       "1234567890123456",
                       "-1234567.12345678",
                       "9\x01",
                       "\x7f",
                       "7\r",
                       "1\t2",
                       "0000000000000000001",
                       "-000000000000005"};
  return odd[static_cast<std::size_t>(rng.uniform() * (sizeof odd / sizeof odd[0])) % (sizeof odd / sizeof odd[0])];
}

// What the parser promises to take: a field of an optional '-' then at most 15 digits and
// dots, one dot at most, a digit at least.
bool plain(const std::string& f) {
  const std::string body = f.substr(!f.empty() && f[0] == '-' ? 1 : 0);
  int dots = 0, digits = 0;
  for (char c : body) {
    if (c == '.') {
      ++dots;
    } else if (c >= '0' && c <= '9') {
      ++digits;
    } else {
      return false;
    }
  }
  return body.size() <= 15 && dots <= 1 && digits >= 1;
}

bool has_control(const std::string& s, char separator) {
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 || u == 0x7F) && c != separator) return true;
  }
  return false;
}

TEST(WideLineParser, TakesThePlainLinesAndGivesFastFloatsDoubles) {
  if (!wide_lines_available()) GTEST_SKIP() << "this processor has no AVX-512 VBMI2 (or TRIAX_NO_AVX512 is set)";
  sim::Random rng(31);
  const char separators[] = {',', ';', '\t', ' '};
  int taken = 0, declined = 0;
  for (int i = 0; i < 200000; ++i) {
    const auto fields = static_cast<std::size_t>(2 + rng.uniform() * 14);
    const char separator = separators[i % 4];
    std::vector<std::pair<std::size_t, int>> wanted;
    for (std::size_t c = 0; c < fields; ++c) {
      if (rng.uniform() < 0.6 || (c + 1 == fields && wanted.empty()))
        wanted.push_back({c, static_cast<int>(wanted.size())});
    }
    const WideLineParser parser(fields, separator, wanted);
    ASSERT_TRUE(parser.usable());
    // Mostly good lines, so that one bad field is what the parser must notice.
    const bool all_good = rng.uniform() < 0.5;
    std::vector<std::string> values;
    std::string line;
    for (std::size_t c = 0; c < fields; ++c) {
      std::string f = random_field(rng);
      while (all_good && !plain(f)) f = random_field(rng);
      values.push_back(f);
      line += (c ? std::string(1, separator) : std::string()) + f;
    }
    // Now and then another field count, a CRLF ending, a comment.
    const double shape = rng.uniform();
    std::size_t count = fields;
    if (shape < 0.05) line += separator + std::string("1.5"), ++count;
    const bool crlf = shape > 0.9;
    if (shape > 0.05 && shape < 0.08) line = "#" + line;
    const std::string text = line + (crlf ? "\r\n" : "\n") + "0.5,0.25\n" + std::string(256, '7');
    std::vector<double> out(wanted.size(), -1.0);
    std::vector<double*> columns(wanted.size());
    for (std::size_t k = 0; k < wanted.size(); ++k) columns[k] = &out[k];
    const std::ptrdiff_t length = parser.parse(text.data(), text.data() + text.size(), columns.data(), 0);

    // The reference, as the general path reads it: the text up to its first '\n', one '\r'
    // before it taken off, split at the separator; no control byte in it, every wanted field
    // plain, the '\r' (if any) within the 128 bytes read.
    std::string first = text.substr(0, text.find('\n'));
    const bool cr = first.back() == '\r';
    if (cr) first.pop_back();
    std::vector<std::string> split;
    std::size_t from = 0;
    while (true) {
      const std::size_t to = first.find(separator, from);
      split.push_back(first.substr(from, to == std::string::npos ? std::string::npos : to - from));
      if (to == std::string::npos) break;
      from = to + 1;
    }
    bool expect = first.size() < 128 && split.size() == fields && first[0] != '#' && first[0] != ' ' &&
                  !has_control(first, separator);
    for (const auto& [c, slot] : wanted) expect = expect && plain(split[c]);
    ASSERT_EQ(length >= 0, expect) << "[" << first << "] fields " << fields << " sep '" << separator << "'";
    if (length < 0) {
      ++declined;
      continue;
    }
    ++taken;
    ASSERT_EQ(static_cast<std::size_t>(length), first.size() + (cr ? 1 : 0));
    for (const auto& [c, slot] : wanted) {
      const std::string& v = split[c];
      double reference = 0;
      const auto r = fast_float::from_chars(v.data(), v.data() + v.size(), reference);
      ASSERT_EQ(r.ptr, v.data() + v.size()) << v;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(out[static_cast<std::size_t>(slot)]),
                std::bit_cast<std::uint64_t>(reference))
          << "field " << c << " [" << v << "]";
    }
  }
  EXPECT_GT(taken, 50000);
  EXPECT_GT(declined, 50000);
}

TEST(WideLineParser, ReadsFieldsUpTo127BytesIn) {
  if (!wide_lines_available()) GTEST_SKIP() << "this processor has no AVX-512 VBMI2 (or TRIAX_NO_AVX512 is set)";
  // Seven fields of a sign and 15 digits and a dot, then one not wanted: the line ends at
  // byte 127, the last of the 128 read.
  std::string line;
  for (int c = 0; c < 7; ++c) line += fmt::format("-{}.654321{},", 1234567 + c, c);
  line += "12345678";
  ASSERT_EQ(line.size(), 127u);
  std::vector<std::pair<std::size_t, int>> wanted;
  for (int c = 0; c < 7; ++c) wanted.push_back({static_cast<std::size_t>(c), c});
  const WideLineParser parser(8, ',', wanted);
  const std::string text = line + "\n" + std::string(128, '0');
  std::vector<double> out(7);
  std::vector<double*> columns;
  for (double& v : out) columns.push_back(&v);
  ASSERT_EQ(parser.parse(text.data(), text.data() + text.size(), columns.data(), 0), 127);
  for (int c = 0; c < 7; ++c) {
    const std::string field = fmt::format("-{}.654321{}", 1234567 + c, c);
    double reference = 0;
    fast_float::from_chars(field.data(), field.data() + field.size(), reference);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(out[static_cast<std::size_t>(c)]), std::bit_cast<std::uint64_t>(reference))
        << field;
  }
  // One byte more and the '\n' is past the 128 bytes read: the careful path's.
  const std::string longer = line + "5\n" + std::string(128, '0');
  EXPECT_EQ(parser.parse(longer.data(), longer.data() + longer.size(), columns.data(), 0), -1);
  // The line's '\n' must lie before the block's end.
  EXPECT_EQ(parser.parse(text.data(), text.data() + line.size(), columns.data(), 0), -1);
}

}  // namespace
}  // namespace triax::io::detail
