#include "triax/io/text_table.hpp"

#include <gtest/gtest.h>

#include "test_helpers.hpp"
#include "triax/io/recording.hpp"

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

}  // namespace
}  // namespace triax::io
