// Flight logs through the binary: inspect, convert, and the commands that read a file.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "test_helpers.hpp"
#include "triax/io/recording.hpp"

namespace triax {
namespace {

using test::run;
using test::TempDir;

using test::kTriax;
const std::string kLog = std::string(TRIAX_TEST_DATA) + "/logs/sample_log_small.ulg";

TEST(LogCli, InspectListsTheStreamsAndTheParameters) {
  std::string out;
  ASSERT_EQ(run("(" + kTriax + " inspect " + kLog + " --json 2>/dev/null)", &out), 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["format"], "ULog v1");
  EXPECT_EQ(j["streams"].size(), 11u);
  EXPECT_EQ(j["streams"][3]["name"], "sensor_combined[0]");
  EXPECT_EQ(j["streams"][3]["samples"], 1298);
  EXPECT_EQ(j["streams"][3]["sensors"]["accelerometer"], "m/s^2");
  EXPECT_DOUBLE_EQ(j["streams"][3]["first_s"].get<double>(), 20.326716);
  EXPECT_EQ(j["parameters"].size(), 980u);
  ASSERT_EQ(run(kTriax + " inspect " + kLog, &out), 0) << out;
  EXPECT_NE(out.find("vehicle_magnetometer[0]         319         50"), std::string::npos) << out;
  EXPECT_NE(out.find("warning: " + kLog + ": the logger dropped data once"), std::string::npos) << out;
}

// The stream as CSV reads back as the stream: same count, stamps on the log's clock, the
// temperature beside a raw sensor's samples.
TEST(LogCli, ConvertWritesTheStreamAsCsv) {
  TempDir dir;
  std::string out;
  ASSERT_EQ(run(kTriax + " convert " + kLog + " -o " + dir.file("imu.csv"), &out), 0) << out;
  EXPECT_NE(out.find("1298 samples at 204.583 Hz"), std::string::npos) << out;
  const std::string csv = test::read_text(dir.file("imu.csv"));
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,ax,ay,az,gx,gy,gz");
  EXPECT_EQ(csv.substr(20, 10), "20.326716,");
  io::LoadOptions o;
  auto rec = io::load_recording(dir.file("imu.csv"), o);
  ASSERT_TRUE(rec) << rec.error().message;
  EXPECT_EQ(rec->size(), 1298u);
  EXPECT_EQ(rec->t_ns.front(), 20'326'716'000);
  EXPECT_NEAR(rec->rate_hz, 204.583, 1e-3);
  ASSERT_EQ(run(kTriax + " convert " + kLog + " --stream sensor_accel[1] -o -", &out), 0) << out;
  EXPECT_NE(out.find("t,ax,ay,az,temp\n21.310770,0.35673606395721436,"), std::string::npos) << out;
}

// Every command takes the log where it takes a file; a stream that is not there is named
// with what is.
TEST(LogCli, CommandsReadTheLogsStreams) {
  TempDir dir;
  std::string out;
  ASSERT_EQ(run(kTriax + " static " + kLog, &out), 0) << out;
  EXPECT_NE(out.find("1298 samples at 204.583 Hz, 1 still interval"), std::string::npos) << out;
  ASSERT_EQ(run(kTriax + " allan " + kLog + " --stream sensor_combined -o " + dir.file("allan.json"), &out), 0) << out;
  EXPECT_NE(out.find("gyroscope of " + kLog + ": 1298 samples at 204.583 Hz"), std::string::npos) << out;
  // A short hop: the 50 Hz vehicle_magnetometer is read, and refused for what it covers.
  EXPECT_EQ(run(kTriax + " calibrate mag " + kLog + " -o " + dir.file("mag.json"), &out), 2) << out;
  EXPECT_NE(out.find("turn the sensor through all orientations"), std::string::npos) << out;
  EXPECT_EQ(run(kTriax + " calibrate mag " + kLog + " --stream sensor_mag[2] -o " + dir.file("mag.json"), &out), 2);
  EXPECT_NE(out.find("stream sensor_mag[2] has no samples"), std::string::npos) << out;
  // apply rewrites text in place: a log is named as such, with the way out.
  ASSERT_EQ(
      run(kTriax + " simulate six-position --seed 1 -o " + dir.file("six.csv") + " --truth " + dir.file("truth.json"),
          &out),
      0);
  ASSERT_EQ(run(kTriax + " calibrate accel " + dir.file("six.csv") + " -o " + dir.file("cal.json"), &out), 0) << out;
  EXPECT_EQ(run(kTriax + " apply " + dir.file("cal.json") + " " + kLog + " -o " + dir.file("applied.csv"), &out), 2);
  EXPECT_NE(out.find("a PX4 ULog, where a text recording was expected (this command rewrites text); write the "
                     "stream as CSV first: triax convert"),
            std::string::npos)
      << out;
  EXPECT_EQ(run(kTriax + " convert " + kLog + " --stream sensor_baro -o " + dir.file("x.csv"), &out), 2);
  EXPECT_NE(out.find("no stream sensor_baro[0]; the log has: sensor_accel[0]"), std::string::npos) << out;
}

// A ROS 1 bag: the Imu topic by default, NaN magnetometer messages skipped with a warning, and
// a magnetometer of unit vectors refused for calibration with the reason.
TEST(LogCli, RosBagsAreReadAndTheirPitfallsNamed) {
  TempDir dir;
  std::string out;
  const std::string logs = std::string(TRIAX_TEST_DATA) + "/logs/";
  ASSERT_EQ(run(kTriax + " convert " + logs + "phidgets_imu_upside_down.bag -o " + dir.file("imu.csv"), &out), 0)
      << out;
  EXPECT_NE(out.find("13964 samples at 250.007 Hz"), std::string::npos) << out;
  EXPECT_NE(test::read_text(dir.file("imu.csv")).find("\n1360242236.211312933,"), std::string::npos);
  ASSERT_EQ(
      run(kTriax + " convert " + logs + "phidgets_imu_upside_down.bag --stream /imu/mag -o " + dir.file("m.csv"), &out),
      0);
  EXPECT_NE(out.find("6990 of stream /imu/mag's 13964 samples skipped"), std::string::npos) << out;
  EXPECT_EQ(run(kTriax + " calibrate mag " + logs + "sparkfun_razor.bag -o " + dir.file("mag.json"), &out), 2);
  EXPECT_NE(out.find("these are directions (a driver that normalises its output?)"), std::string::npos) << out;
}

}  // namespace
}  // namespace triax
