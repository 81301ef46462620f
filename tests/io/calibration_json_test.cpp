#include "triax/io/calibration_json.hpp"

#include <gtest/gtest.h>

#include "test_helpers.hpp"

namespace triax::io {
namespace {

TEST(CalibrationJson, RoundTripsEveryField) {
  CalibrationFile file;
  Calibration c;
  c.sensor = Sensor::magnetometer;
  c.method = "li";
  c.A << 1.1, 0.01, -0.02, 0.01, 0.95, 0.003, -0.02, 0.003, 1.02;
  c.b << 12.5, -3.25, 150.0;
  c.A_std = Eigen::Matrix3d::Constant(1e-4);
  c.b_std = Eigen::Vector3d(0.1, 0.2, 0.3);
  c.reference = 47.95;
  c.unit = "uT";
  c.samples = 1234;
  c.warnings = {"something"};
  c.options["input"] = "x.csv";
  file[Sensor::magnetometer] = c;
  const std::string text = to_json(file);
  EXPECT_NE(text.find("\"convention\": \"x_hat = A (x_m - b)\""), std::string::npos);
  auto back = calibration_from_json(text, "cal.json");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_TRUE(back->sensors[2]);
  EXPECT_FALSE(back->sensors[0]);
  const Calibration& r = *(*back)[Sensor::magnetometer];
  EXPECT_EQ(r.A, c.A);
  EXPECT_EQ(r.b, c.b);
  EXPECT_EQ(*r.A_std, *c.A_std);
  EXPECT_EQ(*r.b_std, *c.b_std);
  EXPECT_EQ(r.method, "li");
  EXPECT_EQ(r.reference, 47.95);
  EXPECT_EQ(r.samples, 1234u);
  EXPECT_EQ(r.warnings, c.warnings);
  EXPECT_EQ(r.options.at("input"), "x.csv");
}

TEST(CalibrationJson, ErrorsNameTheFileAndWhere) {
  EXPECT_EQ(calibration_from_json("{\n  \"accelerometer\": [1,\n}", "c.json").error().message.substr(0, 23),
            "c.json:3:1: not valid J");
  EXPECT_EQ(calibration_from_json("{\"accelerometer\": {\"A\": [[1,0,0],[0,1,0]], \"b\": [0,0,0]}}", "c.json")
                .error()
                .message,
            "c.json: accelerometer.A: expected 3 rows of 3 numbers");
  EXPECT_EQ(calibration_from_json("{\"gyroscope\": {\"A\": [[1,0,0],[0,1,0],[0,0,1]], \"b\": [0,\"x\",0]}}", "c.json")
                .error()
                .message,
            "c.json: gyroscope.b: element 2: found \"x\", expected a finite number");
  EXPECT_EQ(calibration_from_json("{\"other\": 1}", "c.json").error().message,
            "c.json: found no \"accelerometer\", \"gyroscope\" or \"magnetometer\" entry");
  EXPECT_EQ(read_calibration("/nonexistent/c.json").error().message,
            "/nonexistent/c.json: cannot open: No such file or directory");
}

}  // namespace
}  // namespace triax::io
