#include "triax/io/apply_file.hpp"

#include <gtest/gtest.h>

#include "test_helpers.hpp"

namespace triax::io {
namespace {

using test::TempDir;

CalibrationFile accel_calibration() {
  CalibrationFile file;
  Calibration c;
  c.sensor = Sensor::accelerometer;
  c.A = Eigen::Matrix3d::Identity() * 2.0;
  c.b << 1, 1, 1;
  file[Sensor::accelerometer] = c;
  return file;
}

TEST(ApplyFile, KeepsOtherColumnsHeaderCommentsAndRows) {
  TempDir dir;
  const auto in = dir.write("in.csv", "# comment\nidx,ax,ay,az,temp\n0,2,3,4,25.5\n# mid\n1, 1 ,1,1,hot\n");
  const auto out = dir.file("out.csv");
  auto r = apply_to_file(accel_calibration(), in, out, {});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_EQ(r->rows, 2u);
  EXPECT_EQ(test::read_text(out), "# comment\nidx,ax,ay,az,temp\n0,2,4,6,25.5\n# mid\n1, 0 ,0,0,hot\n");
}

TEST(ApplyFile, FailureLeavesAnExistingOutputUntouched) {
  TempDir dir;
  const auto in = dir.write("in.csv", "ax,ay,az\n1,2,3\n1,x,3\n");
  const auto out = dir.write("out.csv", "precious\n");
  auto r = apply_to_file(accel_calibration(), in, out, {});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, in + ":3:3: found \"x\" in column 2 (ay), expected a number");
  EXPECT_EQ(test::read_text(out), "precious\n");
}

}  // namespace
}  // namespace triax::io
