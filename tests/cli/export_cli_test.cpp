// Parameters out through the binary: from a real log to an autopilot's parameter file in one
// command, and from CAL.json with the recording's error.
#include <gtest/gtest.h>

#include "test_helpers.hpp"

namespace triax {
namespace {

using test::run;
using test::TempDir;

using test::kLogs;
using test::kTriax;

// A PX4 log's raw gyroscope: its offset, and the slot's device id the log states.
TEST(ExportCli, CalibrateFromAUlogToPx4Parameters) {
  TempDir dir;
  std::string out;
  ASSERT_EQ(run(kTriax + " calibrate gyro " + kLogs + "robologs_test.ulg --stream sensor_gyro -o " +
                    dir.file("cal.json") + " --export px4 --export-file " + dir.file("gyro.params"),
                &out),
            0)
      << out;
  EXPECT_NE(out.find("px4 gyroscope: everything else held"), std::string::npos) << out;
  const std::string params = test::read_text(dir.file("gyro.params"));
  EXPECT_NE(params.find("1\t1\tCAL_GYRO0_ID\t3932170\t6\n"), std::string::npos) << params;
  EXPECT_NE(params.find("1\t1\tCAL_GYRO0_XOFF\t"), std::string::npos) << params;
  const std::string cal = test::read_text(dir.file("cal.json"));
  EXPECT_NE(cal.find("\"input_unit\": \"rad/s\""), std::string::npos) << cal;
  EXPECT_NE(cal.find("\"device_id\": 3932170"), std::string::npos) << cal;
  // The same CAL.json to ArduPilot's second gyroscope, and Kalibr's yaml, on standard output.
  ASSERT_EQ(run("(" + kTriax + " export ardupilot " + dir.file("cal.json") + " --instance 1 2>/dev/null)", &out), 0)
      << out;
  EXPECT_NE(out.find("\nINS_GYR2OFFS_X,"), std::string::npos) << out;
  ASSERT_EQ(run("(" + kTriax + " export kalibr " + dir.file("cal.json") + " 2>/dev/null)", &out), 0) << out;
  EXPECT_NE(out.find("model: scale-misalignment"), std::string::npos) << out;
}

// sensor_combined is what PX4 calibrated: parameters fitted to it would apply to raw readings.
TEST(ExportCli, AStreamTheFirmwareCalibratedIsRefusedForItsParameters) {
  TempDir dir;
  std::string out;
  EXPECT_EQ(run(kTriax + " calibrate gyro " + kLogs + "robologs_test.ulg --stream sensor_combined -o " +
                    dir.file("cal.json") + " --export px4 --export-file " + dir.file("gyro.params"),
                &out),
            2)
      << out;
  EXPECT_NE(out.find("the gyroscope was fitted to readings the firmware had calibrated already"), std::string::npos)
      << out;
  EXPECT_NE(out.find("stream sensor_combined[0]: calibrated by PX4"), std::string::npos) << out;
  EXPECT_NE(out.find("fit the raw stream instead (PX4: sensor_accel, sensor_gyro, sensor_mag"), std::string::npos)
      << out;
}

TEST(ExportCli, WhatCannotBeExportedIsRefusedWithTheReason) {
  TempDir dir;
  const std::string cal = dir.write("cal.json", R"json({"triax_version": "0.1.0", "convention": "x_hat = A (x_m - b)",
    "accelerometer": {"A": [[1.01, 0.002, 0], [0, 0.99, 0], [0, 0, 1]], "b": [0.1, -0.2, 0.05], "unit": "m/s^2",
                      "reference": 9.80665}})json");
  std::string out;
  EXPECT_EQ(run(kTriax + " export px4 " + cal, &out), 2) << out;
  EXPECT_NE(out.find("give --accel-raw-unit"), std::string::npos) << out;
  EXPECT_EQ(run(kTriax + " export betaflight " + cal + " --accel-raw-unit m/s^2", &out), 2) << out;
  EXPECT_NE(out.find("export betaflight: expected ardupilot, px4, kalibr or ros"), std::string::npos) << out;
  ASSERT_EQ(run(kTriax + " export ardupilot " + cal + " --accel-raw-unit m/s^2 -o " + dir.file("a.param"), &out), 0)
      << out;
  EXPECT_NE(out.find("ardupilot accelerometer: not held: the cross-axis terms of A"), std::string::npos) << out;
  EXPECT_NE(out.find("over all orientations at 9.80665 m/s^2"), std::string::npos) << out;
  const std::string param = test::read_text(dir.file("a.param"));
  EXPECT_NE(param.find("INS_ACCOFFS_Y,-0.2\n"), std::string::npos) << param;
  EXPECT_NE(param.find("INS_ACCSCAL_X,1.01\n"), std::string::npos) << param;
}

}  // namespace
}  // namespace triax
