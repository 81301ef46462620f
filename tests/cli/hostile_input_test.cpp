// Every finding of the fuzzing run (tests/data/fuzz), each through the commands it broke:
// a clear error naming the file (exit 2), or a result with finite numbers; never an abort
// (exit 134), a null in the JSON, or an output replaced that is not a regular file.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "test_helpers.hpp"

namespace triax {
namespace {

using test::read_text;
using test::run;
using test::TempDir;

using test::kTriax;
const std::string kFuzz = std::string(TRIAX_TEST_DATA) + "/fuzz/";

// Runs the command; expects exit 2 and every fragment in its output.
void expect_refused(const std::string& command, std::initializer_list<const char*> fragments) {
  std::string out;
  EXPECT_EQ(run(command, &out), 2) << command << "\n" << out;
  for (const char* f : fragments)
    EXPECT_NE(out.find(f), std::string::npos) << command << ": no \"" << f << "\" in\n" << out;
}

TEST(HostileInput, NpyHeadersThatLie) {
  TempDir dir;
  // F01: a dimension of 23 digits; F02: rows x cols x 8 wraps past 2^64; F03: a 2 GiB header
  // length in a 370-byte file (refused before anything is allocated).
  for (const char* command : {" calibrate mag ", " allan "}) {
    const std::string tail = std::string(command) == " allan " ? " --rate 100 --sensor mag -o " + dir.file("a.json")
                                                               : " -o " + dir.file("o.json");
    expect_refused(kTriax + command + kFuzz + "F01_npy_shape_digits.npy" + tail, {"F01_npy_shape_digits.npy", "shape"});
    expect_refused(kTriax + command + kFuzz + "F02_npy_shape_overflow.npy" + tail,
                   {"F02_npy_shape_overflow.npy", "shape"});
    expect_refused(kTriax + command + kFuzz + "F03_npy_header_len_huge.npy" + tail, {"truncated .npy header"});
  }
  // F12: a .npy where text is read says so.
  expect_refused(kTriax + " compare " + kFuzz + "F01_npy_shape_digits.npy --sensor mag", {"a .npy array, where text"});
}

// A pipe, a directory or a device where a recording is read: said what it is, at once (a pipe
// is not opened, so no writer is waited for); the readers read a file more than once.
TEST(HostileInput, APipeOrADirectoryIsNotARecording) {
  TempDir dir;
  const std::string fifo = dir.file("stream.csv"), npy_fifo = dir.file("stream.npy"), folder = dir.file("folder");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(npy_fifo.c_str(), 0600), 0);
  std::filesystem::create_directory(folder);
  for (const char* command : {" calibrate mag ", " calibrate imu ", " static ", " inspect "}) {
    expect_refused(kTriax + command + fifo, {"stream.csv: a pipe, where a file was expected", "save it to a file"});
    expect_refused(kTriax + command + folder, {"folder: a directory, where a file was expected"});
  }
  expect_refused(kTriax + " allan " + npy_fifo + " --rate 100", {"stream.npy: a pipe"});
  expect_refused(kTriax + " calibrate mag " + npy_fifo, {"stream.npy: a pipe"});
  expect_refused(kTriax + " calibrate mag /dev/null", {"/dev/null: a character device"});
}

TEST(HostileInput, CalibrationFieldsOfTheWrongType) {
  TempDir dir;
  const std::string cal = kFuzz + "F04_cal_wrong_type.json", rec = kFuzz + "F04_rec.csv";
  expect_refused(kTriax + " apply " + cal + " " + rec + " -o " + dir.file("out.csv"),
                 {"F04_cal_wrong_type.json", "accelerometer.reference", "expected a finite number"});
  expect_refused(kTriax + " evaluate " + rec + " " + cal, {"accelerometer.reference"});
  expect_refused(kTriax + " report " + rec + " " + cal + " -o " + dir.file("r.html"), {"accelerometer.reference"});
  // Null, a bool for a count, a number for a string, nested: each named.
  const struct {
    const char* field;
    const char* where;
  } cases[] = {{R"("method": 3)", "accelerometer.method"},
               {R"("samples": -4)", "accelerometer.samples"},
               {R"("centered": null)", "accelerometer.centered"},
               {R"("statistics": {"converged": "yes"})", "accelerometer.statistics.converged"},
               {R"("quality": {"coverage": "all"})", "accelerometer.quality.coverage"}};
  for (const auto& c : cases) {
    const auto file = dir.write(
        "c.json", std::string(R"({"accelerometer": {"A": [[1,0,0],[0,1,0],[0,0,1]], "b": [0,0,0], )") + c.field + "}}");
    expect_refused(kTriax + " evaluate " + rec + " " + file, {c.where});
  }
  // Found by the CAL.json harness: a number no double holds.
  const auto huge = dir.write("h.json", R"({"accelerometer": {"A": [[1,0,0],[0,1,0],[0,0,1]], "b": [0,0,6e505]}})");
  expect_refused(kTriax + " evaluate " + rec + " " + huge, {"h.json", "number overflow", "a double holds"});
  const auto imu = dir.write("i.json", R"({"gyroscope": {"A": [[1,0,0],[0,1,0],[0,0,1]], "b": [0,0,0]},
                                          "imu": {"threshold_factor": "3"}})");
  expect_refused(kTriax + " evaluate " + rec + " " + imu, {"imu.threshold_factor"});
  // calibrate --update onto it: refused, the file as it was.
  const std::string before = read_text(cal);
  const auto target = dir.write("u.json", before);
  const auto six = dir.file("six.csv");
  std::string out;
  ASSERT_EQ(run(kTriax + " simulate six-position --seed 1 -o " + six, &out), 0) << out;
  expect_refused(kTriax + " calibrate gyro " + six + " -o " + target + " --update", {"accelerometer.reference"});
  EXPECT_EQ(read_text(target), before);
}

TEST(HostileInput, PathsThatAreNotUtf8) {
  TempDir dir;
  const std::string latin = dir.file("lat\xe9.csv");
  std::filesystem::copy_file(kFuzz + "F04_rec.csv", latin);
  expect_refused(kTriax + " calibrate gyro '" + latin + "' -o " + dir.file("o.json"), {"not UTF-8", "rename"});
  EXPECT_FALSE(std::filesystem::exists(dir.file("o.json")));
}

TEST(HostileInput, TimestampsBeyondTheClock) {
  // F06: +-9e9 s, steps of 1e10 s, and a jump of 1e10 s: refused at the line, not overflowed.
  expect_refused(kTriax + " static " + kFuzz + "F06a_time_int64_overflow.csv",
                 {"F06a_time_int64_overflow.csv:2:1", "146 years"});
  expect_refused(kTriax + " static " + kFuzz + "F06b_time_beyond_int64_ns.csv", {"F06b_time_beyond_int64_ns.csv:3:1"});
  expect_refused(kTriax + " static " + kFuzz + "F06c_time_jump_1e10.csv", {"F06c_time_jump_1e10.csv:", "found time"});
  // ROS epoch stamps (1.7e9 s) still work (as seconds in a double: to 2.4e-7 s).
  TempDir dir;
  std::string text = "t,ax,ay,az\n";
  for (int i = 0; i < 3000; ++i) text += std::to_string(1700000000.0 + i * 0.01) + ",0,0,1\n";
  std::string out;
  EXPECT_EQ(run(kTriax + " static " + dir.write("ros.csv", text), &out), 0) << out;
  EXPECT_NE(out.find("3000 samples at 99.99"), std::string::npos) << out;
}

TEST(HostileInput, TextQuirks) {
  TempDir dir;
  std::string out;
  // F07: a byte order mark before a headerless row or a comment is dropped: every row is read
  // as data (the files are too short to calibrate, which is the error).
  expect_refused(kTriax + " calibrate mag " + kFuzz + "F07b_bom_headerless.txt --method li -o " + dir.file("b.json"),
                 {"only 3 samples"});
  expect_refused(
      kTriax + " calibrate mag " + kFuzz + "F07a_bom_before_comment.csv --method li -o " + dir.file("a.json"),
      {"only 2 samples"});
  // F10: CR-only line ends: one short line, not the whole file.
  expect_refused(kTriax + " calibrate mag " + kFuzz + "F10_cr_only_line_ends.csv -o " + dir.file("c.json"),
                 {"F10_cr_only_line_ends.csv:1:", "CR alone"});
  EXPECT_LT(out.size(), 400u);
  // A header a name short: a ragged row at line 2, not "no gyroscope columns".
  const auto short_header = dir.write("h.csv", "t,gx,gy\n0,1,2,3\n0.01,1,2,3\n");
  expect_refused(kTriax + " calibrate gyro " + short_header, {"h.csv:2:", "found 4 fields, expected 3"});
  // F11: "+-5" is no number.
  const auto plus_minus = dir.write("p.csv", "mx,my,mz\n1,2,+-5\n");
  expect_refused(kTriax + " calibrate mag " + plus_minus + " --method li", {"p.csv:2:5", "+-5"});
}

// The nulls in a JSON document, but for the readings that are null by definition where the
// curve has no region for them (ALLAN.json's "conventional").
int nulls(const nlohmann::json& j) {
  if (j.is_null()) return 1;
  int n = 0;
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) n += key == "conventional" ? 0 : nulls(value);
  } else if (j.is_array()) {
    for (const auto& value : j) n += nulls(value);
  }
  return n;
}

// No null (a NaN or an infinity) in a JSON written with exit 0: overflow-safe sums, or a refusal.
TEST(HostileInput, NoNonFiniteOutputs) {
  TempDir dir;
  std::string out;
  // F08a: a magnetometer column of 1e308: the interval means stay finite.
  EXPECT_EQ(run(kTriax + " static " + kFuzz + "F08a_static_mean_overflow.csv --json", &out), 0) << out;
  EXPECT_EQ(out.find("null"), std::string::npos) << out;
  // F08b: one gyro sample of 1e300: the Allan deviation is computed on scaled samples.
  ASSERT_EQ(run(kTriax + " allan " + kFuzz + "F08b_allan_one_1e300_sample.csv -o " + dir.file("b.json"), &out), 0)
      << out;
  EXPECT_EQ(nulls(nlohmann::json::parse(read_text(dir.file("b.json")))), 0);
  // F08c: time steps of 1e-315 s: an infinite rate is refused.
  expect_refused(kTriax + " allan " + kFuzz + "F08c_allan_npy_subnormal_time.npy -o " + dir.file("c.json"),
                 {"median step"});
  // F08d: a value of 1e-320 shown in the report: no null in the page's data.
  ASSERT_EQ(run(kTriax + " report " + kFuzz + "F08d_report_subnormal.csv -o " + dir.file("d.html"), &out), 0) << out;
  const std::string page = read_text(dir.file("d.html"));
  const std::string open = "<script id=\"triax-data\" type=\"application/json\">";
  const auto from = page.find(open) + open.size();
  EXPECT_EQ(nulls(nlohmann::json::parse(page.substr(from, page.find("</script>", from) - from))), 0);
  // An extreme but finite CAL.json: refused, naming the sensor and the row.
  const auto rec = dir.file("t.csv");
  ASSERT_EQ(run(kTriax + " simulate tumble --seed 1 --duration 10 --rate 20 -o " + rec, &out), 0) << out;
  const auto extreme = dir.write(
      "x.json",
      R"({"magnetometer": {"A": [[1,0,0],[0,1,0],[0,0,1]], "b": [-1e308, 1e308, 1e308], "reference": 48.0}})");
  expect_refused(kTriax + " evaluate " + rec + " " + extreme + " --json",
                 {"magnetometer calibration applied", "row 1"});
  expect_refused(kTriax + " report " + rec + " " + extreme + " -o " + dir.file("x.html"),
                 {"beyond the largest double"});
}

// F09: an output that is not a regular file is written through, never replaced.
TEST(HostileInput, OutputsThatAreNotRegularFiles) {
  TempDir dir;
  std::string out;
  const auto rec = dir.file("rec.csv");
  ASSERT_EQ(run(kTriax + " simulate tumble --seed 1 --duration 10 --rate 20 -o " + rec, &out), 0) << out;
  // A symlink: its target gets the calibration, with its permissions; the link stays a link.
  const auto target = dir.write("target.json", "old\n");
  ::chmod(target.c_str(), 0600);
  const auto link = dir.file("link.json");
  std::filesystem::create_symlink("target.json", link);
  ASSERT_EQ(run(kTriax + " calibrate mag " + rec + " -o " + link, &out), 0) << out;
  EXPECT_TRUE(std::filesystem::is_symlink(link));
  EXPECT_NE(read_text(target).find("magnetometer"), std::string::npos);
  struct stat st {};
  ASSERT_EQ(::stat(target.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  // A FIFO: written through (a reader takes the bytes), still a FIFO.
  const auto fifo = dir.file("fifo.json");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  ASSERT_EQ(
      run("(cat " + fifo + " > " + dir.file("read.json") + " &) ; " + kTriax + " calibrate mag " + rec + " -o " + fifo,
          &out),
      0)
      << out;
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  // "-": the calibration on standard output, the messages on standard error.
  ASSERT_EQ(run("(" + kTriax + " calibrate mag " + rec + " -o - 2>/dev/null)", &out), 0) << out;
  EXPECT_EQ(out.rfind("{", 0), 0u) << out;
  EXPECT_EQ(out.find("written to"), std::string::npos) << out;
}

}  // namespace
}  // namespace triax
