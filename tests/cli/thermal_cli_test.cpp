// Thermal calibration through the binary: simulate a warm-up, fit it, apply it, see the drift go.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "test_helpers.hpp"
#include "triax/io/calibration_json.hpp"

namespace triax {
namespace {

using test::run;
using test::TempDir;

using test::kTriax;

// A quarter hour at 50 Hz: the fit's figures hold, the files stay small.
std::string simulate(const TempDir& dir, const std::string& extra = "") {
  const std::string rec = dir.file("warm.csv");
  std::string out;
  EXPECT_EQ(run(kTriax + " simulate thermal --seed 4 --rate 50 --duration 900 -o " + rec + " --truth " +
                    dir.file("truth.json") + " " + extra,
                &out),
            0)
      << out;
  return rec;
}

TEST(ThermalCli, CalibrateApplyAndEvaluate) {
  TempDir dir;
  const std::string rec = simulate(dir);
  std::string out;
  ASSERT_EQ(run(kTriax + " calibrate thermal " + rec + " -o " + dir.file("cal.json"), &out), 0) << out;
  EXPECT_NE(out.find("accelerometer: order 3"), std::string::npos) << out;
  EXPECT_NE(out.find("gyroscope: order 3"), std::string::npos) << out;
  EXPECT_NE(out.find("c0 holds gravity"), std::string::npos) << out;
  auto cal = io::read_calibration(dir.file("cal.json"));
  ASSERT_TRUE(cal) << cal.error().message;
  ASSERT_TRUE(cal->thermal[Sensor::gyroscope]);
  EXPECT_FALSE(cal->thermal[Sensor::magnetometer]);
  const auto truth = io::read_calibration(dir.file("truth.json"));
  ASSERT_TRUE(truth) << truth.error().message;
  // The CLI writes what the library fits: the gyroscope's change against the truth, within 6 sigma.
  const ThermalCalibration& fitted = *cal->thermal[Sensor::gyroscope];
  const ThermalCalibration& known = *truth->thermal[Sensor::gyroscope];
  for (double T : {20.0, 30.0, 50.0, 60.0}) {
    const Eigen::Vector3d error = fitted.bias_change(T) - (known.bias_change(T) - known.bias_change(fitted.T_ref));
    EXPECT_LT((error.cwiseAbs().array() / fitted.bias_change_std(T).array()).maxCoeff(), 6.0) << T;
  }

  // Applied, the drift is gone to the noise of one-minute means (0.002 / sqrt(3000) = 3.7e-5).
  ASSERT_EQ(run(kTriax + " apply " + dir.file("cal.json") + " " + rec + " -o " + dir.file("out.csv"), &out), 0) << out;
  EXPECT_NE(out.find("gyroscope (and its temperature)"), std::string::npos) << out;
  ASSERT_EQ(run("(" + kTriax + " evaluate " + rec + " " + dir.file("cal.json") + " --json 2>/dev/null)", &out), 0)
      << out;
  const auto j = nlohmann::json::parse(out);
  // The report draws the bias against temperature, per axis.
  ASSERT_EQ(run(kTriax + " report " + rec + " " + dir.file("cal.json") + " -o " + dir.file("r.html"), &out), 0) << out;
  const std::string html = test::read_text(dir.file("r.html"));
  EXPECT_NE(html.find("\"thermal\":{\"accelerometer\""), std::string::npos);
  EXPECT_NE(html.find("-thermal-"), std::string::npos);
  for (const char* s : {"accelerometer", "gyroscope"}) {
    const auto& d = j[s]["thermal_drift"];
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(d["before"][k].get<double>(), 5e-4) << s;
      EXPECT_LT(d["after"][k].get<double>(), 3 * 3.7e-5) << s;
    }
  }
}

// Straight to ArduPilot's INS_TCAL; PX4 needs the device id a log states, and says so.
TEST(ThermalCli, CalibrateAndExport) {
  TempDir dir;
  const std::string rec = simulate(dir);
  std::string out;
  ASSERT_EQ(
      run(kTriax + " calibrate thermal " + rec + " -o " + dir.file("cal.json") + " --export ardupilot --export-file " +
              dir.file("t.param") + " --accel-raw-unit g --gyro-raw-unit rad/s",
          &out),
      0)
      << out;
  EXPECT_NE(out.find("held exactly as INS_TCAL1"), std::string::npos) << out;
  const std::string params = test::read_text(dir.file("t.param"));
  EXPECT_NE(params.find("\nINS_TCAL1_ENABLE,1\n"), std::string::npos) << params;
  EXPECT_NE(params.find("\nINS_TCAL1_GYR3_Z,"), std::string::npos) << params;
  EXPECT_EQ(params.find("INS_ACCOFFS"), std::string::npos) << params;
  EXPECT_EQ(run(kTriax + " export px4 " + dir.file("cal.json") + " --accel-raw-unit g --gyro-raw-unit rad/s", &out), 2);
  EXPECT_NE(out.find("device id is not known"), std::string::npos) << out;
}

TEST(ThermalCli, UpdateKeepsTheStaticCalibrationAndApplyRefersToItsTemperature) {
  TempDir dir;
  const std::string rec = simulate(dir);
  std::string out;
  // The truth's static part, as if from an earlier static calibration at T_ref.
  auto truth = io::read_calibration(dir.file("truth.json"));
  ASSERT_TRUE(truth);
  io::CalibrationFile statics;
  statics[Sensor::gyroscope] = (*truth)[Sensor::gyroscope];
  statics[Sensor::gyroscope]->temperature = 30.0;
  ASSERT_TRUE(io::write_calibration(dir.file("cal.json"), statics));
  ASSERT_EQ(
      run(kTriax + " calibrate thermal " + rec + " --sensor gyro --order 2 --update -o " + dir.file("cal.json"), &out),
      0)
      << out;
  EXPECT_NE(out.find("gyroscope: order 2 (asked for)"), std::string::npos) << out;
  auto cal = io::read_calibration(dir.file("cal.json"));
  ASSERT_TRUE(cal);
  ASSERT_TRUE((*cal)[Sensor::gyroscope]);
  EXPECT_EQ((*cal)[Sensor::gyroscope]->temperature, 30.0);
  ASSERT_TRUE(cal->thermal[Sensor::gyroscope]);
  EXPECT_FALSE(cal->thermal[Sensor::accelerometer]);
  EXPECT_EQ(cal->thermal[Sensor::gyroscope]->order, 2);
  // Applied: the raw reading brought to the static calibration's 30 deg C, then A and b.
  const std::string one = dir.write("one.csv", "t,gx,gy,gz,temp\n0,0.1,0.2,0.3,55\n");
  ASSERT_EQ(run(kTriax + " apply " + dir.file("cal.json") + " " + one + " -o " + dir.file("o.csv"), &out), 0) << out;
  const ThermalCalibration& t = *cal->thermal[Sensor::gyroscope];
  const Calibration& g = *(*cal)[Sensor::gyroscope];
  const Eigen::Vector3d expected =
      g.A * (Eigen::Vector3d(0.1, 0.2, 0.3) - (t.bias_change(55) - t.bias_change(30)) - g.b);
  const std::string text = test::read_text(dir.file("o.csv"));
  double x = 0, y = 0, z = 0;
  ASSERT_EQ(std::sscanf(text.c_str(), "t,gx,gy,gz,temp\n0,%lf,%lf,%lf,55", &x, &y, &z), 3) << text;
  EXPECT_NEAR(x, expected[0], 1e-12);
  EXPECT_NEAR(y, expected[1], 1e-12);
  EXPECT_NEAR(z, expected[2], 1e-12);
}

TEST(ThermalCli, RefusalsSayWhy) {
  TempDir dir;
  std::string out;
  // No temperature column.
  const std::string plain = dir.write("plain.csv", "t,gx,gy,gz\n0,0,0,0\n0.01,0,0,0\n");
  EXPECT_EQ(run(kTriax + " calibrate thermal " + plain + " -o " + dir.file("c.json"), &out), 2);
  EXPECT_NE(out.find("found no temperature column"), std::string::npos) << out;
  // Too narrow a range.
  const std::string narrow = simulate(dir, "--temp-peak 20");
  EXPECT_EQ(run(kTriax + " calibrate thermal " + narrow + " -o " + dir.file("c.json"), &out), 2);
  EXPECT_NE(out.find("expected at least 10 deg C"), std::string::npos) << out;
  // Moving throughout.
  const std::string moving = simulate(dir, "--moving");
  EXPECT_EQ(run(kTriax + " calibrate thermal " + moving + " -o " + dir.file("c.json"), &out), 2);
  EXPECT_NE(out.find("moved throughout"), std::string::npos) << out;
  // Bad flags.
  EXPECT_EQ(run(kTriax + " calibrate thermal " + moving + " --order 4", &out), 2);
  EXPECT_NE(out.find("--order 4: expected auto, 1, 2 or 3"), std::string::npos) << out;
  EXPECT_EQ(run(kTriax + " calibrate gyro " + moving + " --order 2", &out), 2);
  EXPECT_NE(out.find("--order applies to calibrate thermal"), std::string::npos) << out;
  EXPECT_EQ(run(kTriax + " calibrate thermal " + moving + " --sensor mag", &out), 2);
  EXPECT_NE(out.find("the recording has no magnetometer"), std::string::npos) << out;
  // A thermal calibration on a file without temperatures is left out, with the reason.
  const std::string rec = simulate(dir);
  ASSERT_EQ(run(kTriax + " calibrate thermal " + rec + " -o " + dir.file("cal.json") + " 2>/dev/null", &out), 0);
  const std::string cold = dir.write("cold.csv", "t,gx,gy,gz\n0,0.1,0.2,0.3\n0.01,0.1,0.2,0.3\n");
  EXPECT_EQ(run(kTriax + " apply " + dir.file("cal.json") + " " + cold + " -o " + dir.file("o.csv"), &out), 2);
  EXPECT_NE(out.find("thermal calibration is left out: the file has no temperature column"), std::string::npos) << out;
}

// A ROS bag logs temperatures on a topic of their own: taken beside the sensor's, by their stamps.
TEST(ThermalCli, ARosTemperatureTopicIsTakenBesideTheSensor) {
  TempDir dir;
  std::string out;
  const std::string bag = std::string(TRIAX_TEST_DATA) + "/logs/inorbit_hardcoded_mag_temp";
  EXPECT_EQ(run(kTriax + " calibrate thermal " + bag + " --stream /my_magnetic_field -o " + dir.file("c.json"), &out),
            2);
  EXPECT_NE(out.find("temperatures from the stream /my_temperature, interpolated"), std::string::npos) << out;
  // 16 s of 1 Hz, 15 s of them within the temperatures' stamps: one bin, refused for what it is.
  EXPECT_NE(
      out.find("1 still bins of 10 s with a temperature (16 still samples of 16, 15 s recorded), expected at least 16"),
      std::string::npos)
      << out;
  // A PX4 log's default stream has no temperature: the ones that do are named.
  const std::string ulog = std::string(TRIAX_TEST_DATA) + "/logs/robologs_test.ulg";
  EXPECT_EQ(run(kTriax + " calibrate thermal " + ulog + " -o " + dir.file("c.json"), &out), 2);
  EXPECT_NE(out.find("the stream sensor_combined[0] has no temperature; these have one: sensor_accel[0]"),
            std::string::npos)
      << out;
}

}  // namespace
}  // namespace triax
