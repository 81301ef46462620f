// Lines taken one at a time, as a live stream brings them: the format learnt from the first
// line naming the magnetometer's columns, then rows, or lines passed over with the reason.
#include "triax/io/text_rows.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <sstream>

#include "test_helpers.hpp"
#include "triax/sim/random.hpp"

namespace triax::io {
namespace {

std::vector<LineOutcome> feed_all(TextRowReader& r, const std::string& text, std::vector<Eigen::Vector3d>* rows) {
  std::vector<LineOutcome> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    out.push_back(r.feed(line));
    if (out.back() == LineOutcome::row && rows) rows->push_back(r.row());
  }
  return out;
}

TEST(TextRows, AHeaderThenRows) {
  TextRowReader r({"port", "", Sensor::magnetometer});
  std::vector<Eigen::Vector3d> rows;
  const auto got = feed_all(r, "t,ax,ay,az,mx,my,mz\r\n0.0,1,2,3,10.5,-20.25,30\r\n0.01,1,2,3,11,-21,31\r\n", &rows);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0], LineOutcome::format);
  EXPECT_TRUE(r.has_format());
  EXPECT_TRUE(r.format().has_header);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0], Eigen::Vector3d(10.5, -20.25, 30));
  EXPECT_EQ(rows[1], Eigen::Vector3d(11, -21, 31));
  const std::string line = "0.02,1,2,3,-1.50,2e3,+7";  // the fields' text as it came
  ASSERT_EQ(r.feed(line), LineOutcome::row);
  EXPECT_EQ(r.row_fields()[0], "-1.50");
  EXPECT_EQ(r.row_fields()[1], "2e3");
  EXPECT_EQ(r.row_fields()[2], "+7");
  EXPECT_EQ(r.rows(), 3u);
  EXPECT_EQ(r.passed_over(), 0u);
}

// Three numbers are x, y, z (as inspect_text names them); the first is a row too.
TEST(TextRows, HeaderlessRowsOfThree) {
  TextRowReader r({"port", "", Sensor::magnetometer});
  std::vector<Eigen::Vector3d> rows;
  const auto got = feed_all(r,
                            "\xEF\xBB\xBF"
                            "1 2 3\n\n# a comment\n4\t5\t6\n",
                            &rows);
  EXPECT_EQ(got[0], LineOutcome::row);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(r.passed_over(), 0u) << "blank lines and comments are not counted";
}

// A board that resets mid-stream: a cut line, its banner, its header again; each is passed
// over with the reason, and the rows around them are taken.
TEST(TextRows, GarbledLinesAreCountedNotFatal) {
  TextRowReader r({"port", "", Sensor::magnetometer});
  std::vector<Eigen::Vector3d> rows;
  const std::string text =
      "IMU9 v2.1 booting\n"  // a banner before any header
      "mx,my,mz\n"           // the header
      "1,2,3\n"
      "4,5\n"                // cut short
      "IMU9 v2.1 booting\n"  // the banner again
      "mx,my,mz\n"           // the header again
      "7,8,x9\n"             // not a number
      "1,\x01,3\n"           // binary
      "1,2,inf\n"            // not finite
      "10,11,12\n";
  const auto got = feed_all(r, text, &rows);
  EXPECT_EQ(got[0], LineOutcome::passed_over);
  EXPECT_EQ(got[4], LineOutcome::passed_over);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1], Eigen::Vector3d(10, 11, 12));
  EXPECT_EQ(r.passed_over(), 7u);
  EXPECT_EQ(r.lines(), 10u);
  // Each says what was found and what was expected.
  TextRowReader q({"port", "", Sensor::magnetometer});
  q.feed("mx,my,mz");
  EXPECT_EQ(q.feed("4,5"), LineOutcome::passed_over);
  EXPECT_EQ(q.reason(), "line 2: found 2 fields, expected 3");
  q.feed("7,8,x9");
  EXPECT_EQ(q.reason(), "line 3: found \"x9\" in column 3 (mz), expected a number");
  q.feed("mx,my,mz");
  EXPECT_EQ(q.reason(), "line 4: the header again (the device restarted?)");
  q.feed("1,2,inf");
  EXPECT_EQ(q.reason(), "line 5: found \"inf\" in column 3 (mz), expected a finite number");
  q.feed("1,\x01,3");
  EXPECT_EQ(q.reason(), "line 6: found binary data (byte 0x01) at character 3, expected text");
}

// Before the format is known, a line that names no magnetometer says why.
TEST(TextRows, ALineWithoutTheColumnsSaysWhy) {
  TextRowReader r({"port", "", Sensor::magnetometer});
  EXPECT_EQ(r.feed("ax,ay,az"), LineOutcome::passed_over);
  EXPECT_FALSE(r.has_format());
  EXPECT_NE(r.reason().find("found no magnetometer columns"), std::string::npos) << r.reason();
  EXPECT_EQ(r.feed("Fs,50.00"), LineOutcome::passed_over);
  EXPECT_EQ(r.reason(), "line 2: a key,value line (a logger's preamble)");
  // Ten numbers name nothing without --columns; with it they are rows.
  EXPECT_EQ(r.feed("1,2,3,4,5,6,7,8,9,10"), LineOutcome::passed_over);
  TextRowReader c({"port", "mx=8,my=9,mz=10", Sensor::magnetometer});
  EXPECT_EQ(c.feed("1,2,3,4,5,6,7,8,9,10"), LineOutcome::row);
  EXPECT_EQ(c.row(), Eigen::Vector3d(8, 9, 10));
}

// Rows under a header that names no magnetometer are not taken for a headerless x, y, z
// (the file reader would refuse the file: so does the stream, row by row).
TEST(TextRows, RowsUnderAHeaderWithoutTheColumnsAreNotXyz) {
  TextRowReader r({"port", "", Sensor::magnetometer});
  EXPECT_EQ(r.feed("t,ax,ay,az"), LineOutcome::passed_over);
  EXPECT_EQ(r.feed("0.01,1,2,3"), LineOutcome::passed_over);
  EXPECT_NE(r.reason().find("line 2: a row under the header of line 1: port: found no magnetometer columns"),
            std::string::npos)
      << r.reason();
  EXPECT_FALSE(r.has_format());
  // A banner of another shape does not hide headerless rows.
  TextRowReader b({"port", "", Sensor::magnetometer});
  EXPECT_EQ(b.feed("IMU v1.2 ready"), LineOutcome::passed_over);
  EXPECT_EQ(b.feed("1,2,3"), LineOutcome::row);
}

// The values are the file reader's, to the bit: a saved stream read back is the same.
TEST(TextRows, ValuesAreTheFileReadersToTheBit) {
  test::TempDir dir;
  sim::Random rng(11);
  std::string text = "mx,my,mz\n";
  for (int i = 0; i < 5000; ++i) {
    const double v[3] = {rng.normal() * 50, rng.normal() * 1e-3, rng.normal() * 1e6};
    const int digits = 1 + i % 17;
    text += fmt::format("{:.{}g},{:.{}g},{:.{}e}\n", v[0], digits, v[1], digits, v[2], digits % 10);
  }
  const auto path = dir.write("rows.csv", text);
  LoadOptions o;
  o.required = {Sensor::magnetometer};
  o.read_time = false;
  auto rec = load_recording(path, o);
  ASSERT_TRUE(rec) << rec.error().message;
  TextRowReader r({"rows", "", Sensor::magnetometer});
  std::vector<Eigen::Vector3d> rows;
  feed_all(r, text, &rows);
  ASSERT_EQ(rows.size(), 5000u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    ASSERT_EQ(rows[i], Eigen::Vector3d((*rec)[Sensor::magnetometer].col(static_cast<Eigen::Index>(i)))) << i;
  }
}

// --format fixes the delimiter: a space-separated line is then one field, not three.
TEST(TextRows, AFormatGivenFixesTheDelimiter) {
  auto csv = delimiter_from_format("csv");
  ASSERT_TRUE(csv && *csv);
  TextRowOptions o{"port", "", Sensor::magnetometer};
  o.delimiter = **csv;
  TextRowReader r(o);
  EXPECT_EQ(r.feed("12 34 56"), LineOutcome::passed_over);
  EXPECT_FALSE(r.has_format());
  EXPECT_EQ(r.feed("12,34,56"), LineOutcome::row);
  EXPECT_EQ(r.row(), Eigen::Vector3d(12, 34, 56));
  TextRowReader a({"port", "", Sensor::magnetometer});
  EXPECT_EQ(a.feed("12 34 56"), LineOutcome::row);
  auto automatic = delimiter_from_format("auto");
  ASSERT_TRUE(automatic);
  EXPECT_FALSE(automatic->has_value());
  auto bad = delimiter_from_format("json");
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().message, "json: expected auto, csv, semicolon, tsv or whitespace");
}

TEST(TextRows, OptionsOutOfRangeAreRefused) {
  EXPECT_TRUE(TextRowOptions{}.validate());
  TextRowOptions o{"port", "", Sensor::accelerometer, {Sensor::gyroscope}};
  EXPECT_TRUE(o.validate());
  o.also = {Sensor::accelerometer};
  EXPECT_EQ(o.validate().error().message, "the accelerometer is asked for twice");
  o.also = {Sensor::gyroscope, Sensor::gyroscope};
  EXPECT_EQ(o.validate().error().message, "the gyroscope is asked for twice");
  o.also.clear();
  o.time_limit = -1;
  EXPECT_FALSE(o.validate());
  o.time_limit = NAN;
  EXPECT_FALSE(o.validate());
}

}  // namespace
}  // namespace triax::io
