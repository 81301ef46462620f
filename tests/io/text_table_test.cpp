#include "triax/io/text_table.hpp"

#include <fast_float/fast_float.h>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "test_helpers.hpp"
#include "triax/io/recording.hpp"
#include "triax/sim/random.hpp"

namespace triax::io {
namespace {

using test::TempDir;

// Reads every column of a file; returns the error message or "".
std::string read_error(const std::string& path, std::size_t skip = 0, int increasing = -1) {
  auto format = inspect_text(path, skip);
  if (!format) return format.error().message;
  ReadOptions options;
  for (std::size_t c = 0; c < format->names.size(); ++c) options.columns.push_back(static_cast<int>(c));
  options.increasing_column = increasing;
  auto table = read_text_table(*format, options);
  return table ? "" : table.error().message;
}

// A logger's key,value lines before the header (the tomisuarez recordings: "Fs,50.00",
// "Initialization time,60") are a preamble, found without skip_lines; so before headerless rows.
TEST(TextTable, KeyValuePreambleIsPassedOver) {
  TempDir dir;
  const auto p = dir.write("pre.csv", "Fs,50.00\nInitialization time,60\nmx,my,mz\n6202,682,4812\n6177,682,4827\n");
  auto format = inspect_text(p);
  ASSERT_TRUE(format) << format.error().message;
  EXPECT_TRUE(format->has_header);
  EXPECT_EQ(format->header_line, 3u);
  ASSERT_EQ(format->names.size(), 3u);
  EXPECT_EQ(format->names[0], "mx");
  ASSERT_EQ(format->preamble.size(), 2u);
  EXPECT_EQ(format->preamble[0], "Fs,50.00");
  ReadOptions options;
  options.columns = {0, 1, 2};
  auto table = read_text_table(*format, options);
  ASSERT_TRUE(table) << table.error().message;
  ASSERT_EQ(table->rows, 2u);
  EXPECT_DOUBLE_EQ(table->values[2][1], 4827);

  const auto bare = dir.write("bare.csv", "Fs,100\n1,2,3\n4,5,6\n");
  auto headerless = inspect_text(bare);
  ASSERT_TRUE(headerless) << headerless.error().message;
  EXPECT_FALSE(headerless->has_header);
  auto rows = read_text_table(*headerless, options);
  ASSERT_TRUE(rows) << rows.error().message;
  ASSERT_EQ(rows->rows, 2u);
  EXPECT_DOUBLE_EQ(rows->values[0][0], 1);

  const auto only = dir.write("only.csv", "Fs,100\nGain,2\n");
  EXPECT_NE(read_error(only).find("preamble"), std::string::npos) << read_error(only);
}

TEST(TextTable, ReadsCsvWithHeaderAndComments) {
  TempDir dir;
  const auto p =
      dir.write("a.csv", "# recorded by hand\nt,ax,ay,az\n0.0,1,2,3\n# pause\n\n0.01, 4 ,5,6\n0.02,7,8,+9e0\n");
  auto format = inspect_text(p);
  ASSERT_TRUE(format) << format.error().message;
  EXPECT_EQ(format->delimiter, Delimiter::comma);
  EXPECT_TRUE(format->has_header);
  EXPECT_EQ(format->header_line, 2u);
  ASSERT_EQ(format->names.size(), 4u);
  EXPECT_EQ(format->names[1], "ax");
  ReadOptions options;
  options.columns = {0, 3};
  auto table = read_text_table(*format, options);
  ASSERT_TRUE(table) << table.error().message;
  ASSERT_EQ(table->rows, 3u);
  EXPECT_DOUBLE_EQ(table->values[0][1], 0.01);
  EXPECT_DOUBLE_EQ(table->values[1][2], 9.0);
}

TEST(TextTable, WhitespaceHeaderlessFourColumnsIsTimeXYZ) {
  TempDir dir;
  const auto p = dir.write("imu_tk.mat", "   0.0299   32768 32770   36429\n 0.0399\t32767  32771 36430\r\n");
  auto format = inspect_text(p);
  ASSERT_TRUE(format);
  EXPECT_EQ(format->delimiter, Delimiter::whitespace);
  EXPECT_FALSE(format->has_header);
  EXPECT_EQ(format->names, (std::vector<std::string>{"t", "x", "y", "z"}));
  EXPECT_EQ(read_error(p), "");
}

TEST(TextTable, TabAndSemicolonDelimiters) {
  TempDir dir;
  const auto tsv = dir.write("a.tsv", "mx\tmy\tmz\n1\t2\t3\n");
  const auto ssv = dir.write("a.txt", "mx;my;mz\n1;2;3\n");
  EXPECT_EQ(inspect_text(tsv)->delimiter, Delimiter::tab);
  EXPECT_EQ(inspect_text(ssv)->delimiter, Delimiter::semicolon);
  EXPECT_EQ(read_error(tsv), "");
  EXPECT_EQ(read_error(ssv), "");
}

TEST(TextTable, RaggedRowNamesLineAndColumn) {
  TempDir dir;
  const auto p = dir.write("r.csv", "t,ax,ay,az\n0,1,2,3\n1,1,2\n");
  EXPECT_EQ(read_error(p), p + ":3:6: found 3 fields, expected 4 (as in the header on line 1)");
  const auto q = dir.write("q.csv", "t,ax,ay,az\n0,1,2,3,4\n");
  EXPECT_EQ(read_error(q), q + ":2:9: found 5 fields, expected 4 (as in the header on line 1)");
}

TEST(TextTable, NonNumberNamesLineColumnAndHeader) {
  TempDir dir;
  const auto p = dir.write("n.csv", "t,ax,ay,az\n0,1,2,3\n0.1,1,abc,3\n");
  EXPECT_EQ(read_error(p), p + ":3:7: found \"abc\" in column 3 (ay), expected a number");
}

TEST(TextTable, EmptyFieldIsNotANumber) {
  TempDir dir;
  const auto p = dir.write("e.csv", "t,ax,ay,az\n0,1,,3\n");
  EXPECT_EQ(read_error(p), p + ":2:5: found \"\" in column 3 (ay), expected a number");
}

TEST(TextTable, NanInfAndOverflowAreRejected) {
  TempDir dir;
  EXPECT_EQ(read_error(dir.write("a.csv", "x,y,z\n1,nan,3\n")),
            dir.file("a.csv") + ":2:3: found \"nan\" in column 2 (y), expected a finite number");
  EXPECT_EQ(read_error(dir.write("b.csv", "x,y,z\n1,2,-inf\n")),
            dir.file("b.csv") + ":2:5: found \"-inf\" in column 3 (z), expected a finite number");
  EXPECT_EQ(read_error(dir.write("c.csv", "x,y,z\n1e999,2,3\n")),
            dir.file("c.csv") + ":2:1: found \"1e999\" in column 1 (x), expected a finite number");
}

TEST(TextTable, EmptyFileAndHeaderOnly) {
  TempDir dir;
  const auto empty = dir.write("empty.csv", "");
  EXPECT_EQ(read_error(empty), empty + ": the file is empty, expected a header or rows of numbers");
  const auto comments = dir.write("c.csv", "# nothing\n\n");
  EXPECT_EQ(read_error(comments), comments + ": found only comments and blank lines, expected rows of numbers");
  const auto header = dir.write("h.csv", "t,ax,ay,az\n");
  EXPECT_EQ(read_error(header), header + ":1: found a header but no data rows, expected rows of numbers below it");
  // Through a recording's layout too (the reader hands it blocks without rows).
  const auto sensors = dir.write("s.csv", "t;ax;ay;az\n");
  auto rec = load_recording(sensors, {});
  ASSERT_FALSE(rec);
  EXPECT_EQ(rec.error().message, sensors + ":1: found a header but no data rows, expected rows of numbers below it");
}

// The reader looks for binary bytes sixty-four at a time: each of the 256 byte values, in a
// row deep in the file, is called binary exactly when it is no text (control characters but
// tab, line ends, vertical tab, form feed; DEL), and found at its line and column.
TEST(TextTable, EveryBinaryByteIsFoundWhereverItIs) {
  TempDir dir;
  std::string rows = "t,x,y,z\n";
  for (int i = 0; i < 40; ++i) rows += fmt::format("{},1.5,-2.25,3\n", i);
  for (int byte = 0; byte < 256; ++byte) {
    if (byte == '\n' || byte == '\r') continue;  // line ends, which split lines
    const std::string row = "40,1.5,-2" + std::string(1, static_cast<char>(byte)) + ".25,3\n";
    const auto path = dir.write("b.csv", rows + row + rows.substr(8));
    const bool binary = byte < 0x09 || (byte > 0x0D && byte < 0x20) || byte == 0x7F;
    const std::string error = read_error(path);
    if (binary) {
      EXPECT_EQ(error, fmt::format("{}:42:10: found binary data (byte 0x{:02x}), expected text", path, byte));
    } else {
      EXPECT_EQ(error.find("binary"), std::string::npos) << "byte " << byte << ": " << error;
    }
  }
}

// A line of plain numbers is indexed whole and only the columns asked for are parsed: a byte
// of no text in another column must be found all the same, with "\n" and "\r\n" line ends,
// commas or spaces between the fields.
TEST(TextTable, BinaryInAColumnNotAskedForIsFoundToo) {
  TempDir dir;
  for (const char* sep : {",", " "}) {
    for (const char* end : {"\n", "\r\n"}) {
      const auto line = [&](const std::string& t, const std::string& y) {
        return fmt::format("{1}{0}1.5{0}{2}{0}3{3}", sep, t, y, end);
      };
      std::string rows;
      for (int i = 0; i < 40; ++i) rows += line(std::to_string(i), "-2.25");
      const std::string header = fmt::format("t{0}x{0}y{0}z{1}", sep, end);
      for (int byte = 1; byte < 256; ++byte) {
        // Line ends, and what parts fields.
        if (byte == '\n' || byte == '\r' || byte == sep[0] || (sep[0] == ' ' && byte == '\t')) continue;
        const std::string odd = line("40", "-2" + std::string(1, static_cast<char>(byte)) + ".25");
        const auto path = dir.write("b.csv", header + rows + odd + rows);
        auto format = inspect_text(path);
        ASSERT_TRUE(format) << format.error().message;
        ReadOptions options;
        options.columns = {1, 3};  // x and z: the byte is in y
        const auto table = read_text_table(*format, options);
        const bool binary = byte < 0x09 || (byte > 0x0D && byte < 0x20) || byte == 0x7F;
        if (binary) {
          ASSERT_FALSE(table) << "byte " << byte;
          EXPECT_EQ(table.error().message,
                    fmt::format("{}:42:10: found binary data (byte 0x{:02x}), expected text", path, byte));
        } else {
          ASSERT_TRUE(table) << "byte " << byte << ": " << table.error().message;
          EXPECT_EQ(table->rows, 81u);
          EXPECT_EQ(table->values[0][40], 1.5);
          EXPECT_EQ(table->values[1][40], 3.0);
        }
      }
    }
  }
}

TEST(TextTable, BinaryJunkIsRejected) {
  TempDir dir;
  std::string junk = "t,ax,ay,az\n0,1,2,3\n0,1";
  junk += '\0';
  junk += "\x01\x02,3,4\n";
  const auto p = dir.write("b.csv", junk);
  EXPECT_EQ(read_error(p), p + ":3:4: found binary data (byte 0x00), expected text");
  std::string head =
      "\x7f"
      "ELF\x02\x01";
  const auto q = dir.write("elf", head);
  EXPECT_EQ(read_error(q), q + ":1:1: found binary data (byte 0x7f), expected text");
}

TEST(TextTable, MissingFile) {
  EXPECT_EQ(read_error("/nonexistent/rec.csv"), "/nonexistent/rec.csv: cannot open: No such file or directory");
}

TEST(TextTable, TimestampsMustIncrease) {
  TempDir dir;
  const auto p = dir.write("t.csv", "t,x,y,z\n0.0,1,2,3\n0.1,1,2,3\n0.1,1,2,3\n");
  EXPECT_EQ(read_error(p, 0, 0), p + ":4:1: found time \"0.1\" after 0.1, expected strictly increasing timestamps");
}

// Lines taken many at a time (the AVX-512 parser's) are checked row by row: the error names
// the row that goes back, its line and its column, and the limit as the other path does.
// Runs of lines the fast paths decline (exponents) and take (plain decimals) in turn, long
// and short, a comment among them: every value is fast_float's, wherever the reader switches
// from one way to the other.
TEST(TextTable, RunsOfExponentsAndPlainDecimalsReadAlike) {
  TempDir dir;
  sim::Random rng(53);
  std::string text = "t,x,y\n";
  std::vector<std::string> fields;
  int row = 0;
  const int runs[] = {3, 40, 700, 1, 300, 17, 2000, 600, 9};
  for (std::size_t r = 0; r < std::size(runs); ++r) {
    const int run = runs[r];
    const bool exponents = r % 2 == 0;
    for (int k = 0; k < run; ++k, ++row) {
      const double v = (rng.uniform() - 0.5) * std::pow(10.0, rng.uniform(-3, 3));
      const std::string t = fmt::format("{:.3f}", 0.01 * row);
      const std::string x = exponents ? fmt::format("{:.8e}", v) : fmt::format("{:.7f}", v);
      const std::string y = exponents ? fmt::format("{:.6e}", -v) : fmt::format("{:.5f}", -v);
      text += t + "," + x + "," + y + "\n";
      fields.insert(fields.end(), {t, x, y});
    }
    if (run == 300) text += "# a comment between the runs\n";
  }
  const auto p = dir.write("runs.csv", text);
  auto format = inspect_text(p);
  ASSERT_TRUE(format) << format.error().message;
  ReadOptions options;
  options.columns = {0, 1, 2};
  options.increasing_column = 0;
  auto table = read_text_table(*format, options);
  ASSERT_TRUE(table) << table.error().message;
  ASSERT_EQ(table->rows, static_cast<std::size_t>(row));
  for (std::size_t i = 0; i < table->rows; ++i) {
    for (std::size_t c = 0; c < 3; ++c) {
      const std::string& f = fields[3 * i + c];
      double expected = 0;
      fast_float::from_chars(f.data(), f.data() + f.size(), expected);
      ASSERT_EQ(table->values[c][i], expected) << "row " << i << " column " << c << " [" << f << "]";
    }
  }
}

TEST(TextTable, TimestampsMustIncreaseWithinARunOfPlainLines) {
  TempDir dir;
  std::string text = "x,t,y\n";
  for (int k = 0; k < 40; ++k) text += fmt::format("{}.5,{}.25,-7.125\n", k, k == 31 ? 29 : k);
  const auto p = dir.write("t.csv", text);
  EXPECT_EQ(read_error(p, 0, 1),
            p + ":33:6: found time \"29.25\" after 30.25, expected strictly increasing timestamps");
  std::string far = "x,t,y\n1.5,0.25,2\n2.5,0.5,2\n3.5,99999999999999.5,2\n";
  const auto q = dir.write("far.csv", far);
  auto format = inspect_text(q);
  ASSERT_TRUE(format);
  ReadOptions options;
  options.columns = {0, 1, 2};
  options.increasing_column = 1;
  options.increasing_limit = 1e9;
  auto table = read_text_table(*format, options);
  ASSERT_FALSE(table);
  EXPECT_EQ(table.error().message,
            q + ":4:5: found time \"99999999999999.5\", expected within +-1e+09 in the time unit "
                "(146 years: a clock in another unit, or a jump)");
}

TEST(TextTable, SkipLinesPassesOverAPreamble) {
  TempDir dir;
  const auto p = dir.write("mpu.csv",
                           "Fs,100\nLogging Type,0\nInitialization time,36.5\nWaiting time,3\n"
                           "ax,ay,az,gx,gy,gz\n1,2,3,4,5,6\n7,8,9,10,11,12\n");
  // The key,value preamble is found without the skip too.
  EXPECT_EQ(read_error(p), "");
  EXPECT_EQ(inspect_text(p)->header_line, 5u);
  EXPECT_EQ(read_error(p, 4), "");
  EXPECT_EQ(inspect_text(p, 4)->header_line, 5u);
}

TEST(TextTable, OtherColumnsMayHoldText) {
  TempDir dir;
  const auto p = dir.write("l.csv", "part,ax,ay,az\nx_p,1,2,3\nx_a,4,5,6\n");
  auto format = inspect_text(p);
  ASSERT_TRUE(format);
  ReadOptions options;
  options.columns = {1, 2, 3};
  auto table = read_text_table(*format, options);
  ASSERT_TRUE(table) << table.error().message;
  EXPECT_EQ(table->rows, 2u);
}

// Large files are parsed by two threads: the result and the error lines must not change.
TEST(TextTable, ParallelBlocksGiveTheSameRowsAndLines) {
  TempDir dir;
  std::string text = "t,ax,ay,az\n";
  const int rows = 200000;
  for (int i = 0; i < rows; ++i) text += std::to_string(i) + ",1.5,-2.25," + std::to_string(i % 7) + "\n";
  const auto good = dir.write("big.csv", text);
  auto format = inspect_text(good);
  ASSERT_TRUE(format);
  for (int threads : {1, 2}) {
    ReadOptions options;
    options.columns = {0, 3};
    options.increasing_column = 0;
    options.threads = threads;
    auto table = read_text_table(*format, options);
    ASSERT_TRUE(table) << table.error().message;
    ASSERT_EQ(table->rows, static_cast<std::size_t>(rows));
    EXPECT_EQ(table->values[0][150000], 150000.0);
    EXPECT_EQ(table->values[1][150001], 150001 % 7);
  }
  // A bad value late in the file (second half) still gets its exact line.
  text += "200000,1,x,2\n";
  const auto bad = dir.write("bad.csv", text);
  for (int threads : {1, 2}) {
    auto f2 = inspect_text(bad);
    ReadOptions options;
    options.columns = {0, 1, 2, 3};
    options.threads = threads;
    auto table = read_text_table(*f2, options);
    ASSERT_FALSE(table);
    EXPECT_EQ(table.error().message, bad + ":200002:10: found \"x\" in column 3 (ay), expected a number");
  }
}

// Lines of plain numbers go the indexed way, the rest (exponents, '+', spaces, lines over
// 128 bytes, CR LF, a last line without its end) the general way: every value must be
// fast_float's, whichever way its line went, and columns not asked for are never parsed.
TEST(TextTable, EveryFormOfNumberReadsAsFastFloatsValue) {
  // Commas, and spaces (one space parts most fields, and the lines so parted are indexed).
  for (const char* sep : {",", " "}) {
    TempDir dir;
    sim::Random rng(31);
    std::string text = fmt::format("t{0}a{0}b{0}c{0}d\n", sep);
    std::vector<std::vector<std::string>> rows;
    for (int i = 0; i < 30000; ++i) {
      std::vector<std::string> fields{std::to_string(i)};
      for (int c = 0; c < 4; ++c) {
        const double v = (rng.uniform() < 0.5 ? -1 : 1) * std::pow(10.0, rng.uniform(-9, 6)) * rng.uniform();
        const int form = static_cast<int>(rng.uniform() * 8);
        fields.push_back(form == 0   ? fmt::format("{:.7e}", v)
                         : form == 1 ? fmt::format("{:.17g}", v)
                         : form == 2 ? fmt::format(" {:.6f} ", v)
                         : form == 3 ? fmt::format("+{:.5f}", std::abs(v))
                         : form == 4 ? fmt::format("{:.40f}", v)  // a line over 128 bytes
                                     : fmt::format("{:.9g}", v));
      }
      rows.push_back(fields);
      text += fmt::format("{}{}", fmt::join(fields, sep), i % 5 == 0 ? "\r\n" : "\n");
    }
    text.pop_back();  // the last line without its end
    if (text.back() == '\r') text.pop_back();
    const auto path = dir.write("forms.csv", text);
    auto format = inspect_text(path);
    ASSERT_TRUE(format) << format.error().message;
    EXPECT_EQ(format->delimiter, sep[0] == ',' ? Delimiter::comma : Delimiter::whitespace);
    for (int threads : {1, 2}) {
      ReadOptions options;
      options.columns = {4, 0, 2};
      options.threads = threads;
      auto table = read_text_table(*format, options);
      ASSERT_TRUE(table) << table.error().message;
      ASSERT_EQ(table->rows, rows.size());
      for (std::size_t r = 0; r < rows.size(); ++r) {
        for (std::size_t k = 0; k < options.columns.size(); ++k) {
          std::string_view field = rows[r][static_cast<std::size_t>(options.columns[k])];
          while (field.front() == ' ' || field.front() == '+') field.remove_prefix(1);
          while (field.back() == ' ') field.remove_suffix(1);
          double expected = 0;
          fast_float::from_chars(field.data(), field.data() + field.size(), expected);
          ASSERT_EQ(table->values[k][r], expected)
              << "row " << r << ": " << rows[r][static_cast<std::size_t>(options.columns[k])];
        }
      }
    }
  }
}

// Each thread reads its own blocks (256 KiB for a file of a few MB) and takes the lines that
// start in them: lines across the blocks' edges, comment lines longer than a block, a
// preamble and a file without its last line end must give the rows one thread gives, and
// errors their exact lines, wherever they fall.
TEST(TextTable, BlocksOwnTheLinesThatStartInThem) {
  TempDir dir;
  std::string text = "# made by a test\nt,x,y\n";
  std::vector<double> expected_t;
  sim::Random rng(5);
  int line = 2;
  std::vector<int> line_of_row;
  for (int i = 0; i < 60000; ++i) {
    if (i % 9000 == 4500) {
      text.push_back('#');
      text.append(static_cast<std::size_t>(300000 + i), 'c');  // longer than a block
      text.push_back('\n');
      ++line;
    }
    // Rows of varied length, so their ends fall on every offset of a block's edge.
    const int pad = static_cast<int>(rng.uniform() * 40);
    text += fmt::format("{},{:>{}}{:.{}f},{}\n", i, "", pad % 3, rng.uniform(), pad, i % 11);
    ++line;
    expected_t.push_back(i);
    line_of_row.push_back(line);
  }
  text.pop_back();  // no line end after the last row
  const auto good = dir.write("edges.csv", text);
  ASSERT_GT(text.size(), 3u << 20);
  auto format = inspect_text(good);
  ASSERT_TRUE(format) << format.error().message;
  std::vector<std::vector<double>> by_threads;
  for (int threads : {1, 2}) {
    ReadOptions options;
    options.columns = {0, 1, 2};
    options.increasing_column = 0;
    options.threads = threads;
    auto table = read_text_table(*format, options);
    ASSERT_TRUE(table) << table.error().message;
    ASSERT_EQ(table->rows, expected_t.size());
    EXPECT_EQ(table->values[0], expected_t);
    by_threads.push_back(table->values[1]);
  }
  EXPECT_EQ(by_threads[0], by_threads[1]);
  // A time out of order in the first row of a block, where the order is checked across
  // blocks, and in the middle of one: the same message and line as one thread gives. The
  // blocks as read_text_table cuts them for two threads: a sixteenth of the file, within
  // 256 KiB .. 4 MiB, from the first data row.
  const std::size_t block = std::clamp<std::size_t>(text.size() / 16, 256u << 10, 4u << 20);
  const std::size_t data_start = text.find('\n', text.find('\n') + 1) + 1;
  for (int k = 1; k < 10; ++k) {
    const std::size_t edge = data_start + static_cast<std::size_t>(k) * block;
    std::size_t row_start = text.find('\n', edge - 1) + 1;
    if (k % 2 == 0) row_start = text.find('\n', row_start) + 1;  // and one row after
    if (text[row_start] == '#') continue;                        // a long comment there
    const std::size_t comma = text.find(',', row_start);
    const int row = std::stoi(text.substr(row_start, comma - row_start));
    std::string earlier = std::to_string(row - 2);
    earlier.insert(0, comma - row_start - earlier.size(), ' ');  // the same length: the edges stay
    std::string broken = text;
    broken.replace(row_start, comma - row_start, earlier);
    const auto path = dir.write("broken.csv", broken);
    for (int threads : {1, 2}) {
      auto f = inspect_text(path);
      ASSERT_TRUE(f);
      ReadOptions options;
      options.columns = {0, 1, 2};
      options.increasing_column = 0;
      options.threads = threads;
      auto table = read_text_table(*f, options);
      ASSERT_FALSE(table);
      EXPECT_EQ(table.error().message,
                fmt::format("{}:{}:{}: found time \"{}\" after {}, expected strictly increasing timestamps", path,
                            line_of_row[static_cast<std::size_t>(row)],
                            1 + earlier.size() - std::to_string(row - 2).size(), std::to_string(row - 2), row - 1))
          << threads << " threads, row " << row;
    }
  }
}

}  // namespace
}  // namespace triax::io
