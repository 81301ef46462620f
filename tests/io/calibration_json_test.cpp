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
  ASSERT_TRUE(back->sensors[Sensor::magnetometer]);
  EXPECT_FALSE(back->sensors[Sensor::accelerometer]);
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

// The gyroscope's turn misfit has its own place; a file written before it was kept in the
// norm's place reads into it.
TEST(CalibrationJson, TheTurnMisfitHasItsOwnPlace) {
  CalibrationFile file;
  Calibration g;
  g.sensor = Sensor::gyroscope;
  g.method = "imu";
  g.stats.turn_misfit = TurnMisfit{0.031, 0.0042};
  file[Sensor::gyroscope] = g;
  const std::string text = to_json(file);
  EXPECT_NE(text.find("\"turn_misfit_rad\""), std::string::npos) << text;
  auto back = calibration_from_json(text, "cal.json");
  ASSERT_TRUE(back) << back.error().message;
  const Calibration& r = *(*back)[Sensor::gyroscope];
  ASSERT_TRUE(r.stats.turn_misfit);
  EXPECT_EQ(r.stats.turn_misfit->before_rad, 0.031);
  EXPECT_EQ(r.stats.turn_misfit->after_rad, 0.0042);
  EXPECT_EQ(r.stats.norm_rms_after, 0.0);

  const std::string old_text = R"({"gyroscope": {"A": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "b": [0, 0, 0],
    "method": "imu", "statistics": {"norm_rms_before": 0.031, "norm_rms_after": 0.0042}}})";
  auto old = calibration_from_json(old_text, "old.json");
  ASSERT_TRUE(old) << old.error().message;
  const Calibration& o = *(*old)[Sensor::gyroscope];
  ASSERT_TRUE(o.stats.turn_misfit);
  EXPECT_EQ(o.stats.turn_misfit->after_rad, 0.0042);
  EXPECT_EQ(o.stats.norm_rms_after, 0.0);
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
            "c.json: found no \"accelerometer\", \"gyroscope\", \"magnetometer\" or \"thermal\" entry");
  // The magnetometer's model and loss are names from a known list.
  const std::string mag = "{\"magnetometer\": {\"A\": [[1,0,0],[0,1,0],[0,0,1]], \"b\": [0,0,0], \"quality\": ";
  EXPECT_EQ(calibration_from_json(mag + "{\"model\": \"round\"}}}", "c.json").error().message,
            "c.json: magnetometer.quality.model: found \"round\", expected hard, diagonal, full or planar");
  EXPECT_EQ(calibration_from_json(mag + "{\"model\": \"planar\", \"loss\": \"l2\"}}}", "c.json").error().message,
            "c.json: magnetometer.quality.loss: found \"l2\", expected none, huber or cauchy");
  auto planar = calibration_from_json(mag + "{\"model\": \"planar\", \"loss\": \"cauchy\"}}}", "c.json");
  ASSERT_TRUE(planar) << planar.error().message;
  EXPECT_EQ((*planar)[Sensor::magnetometer]->magnetometer_quality->model, MagModel::planar);
  EXPECT_EQ((*planar)[Sensor::magnetometer]->magnetometer_quality->loss, RobustLoss::cauchy);
  EXPECT_EQ(read_calibration("/nonexistent/c.json").error().message,
            "/nonexistent/c.json: cannot open: No such file or directory");
}

TEST(CalibrationJson, RoundTripsAThermalSection) {
  CalibrationFile file;
  ThermalCalibration t;
  t.sensor = Sensor::gyroscope;
  t.T_ref = 40.5;
  t.T_min = 15.25;
  t.T_max = 64.75;
  t.order = 2;
  t.order_reason = "asked for";
  for (std::size_t a = 0; a < 3; ++a) {
    t.coefficients[a] = {0.01 * static_cast<double>(a), 1e-4, -3e-6};
    t.coefficients_std[a] = {1e-6, 1e-7, 1e-9};
    t.covariance[a] = Eigen::Matrix3d::Identity() * 1e-12;
    t.covariance[a](0, 1) = t.covariance[a](1, 0) = 2e-13;
  }
  t.unit = "rad/s";
  t.residual_rms = {1e-5, 2e-5, 3e-5};
  t.noise_inflation = 1.25;
  t.hysteresis = Eigen::Vector3d(1e-5, 2e-5, 3e-5);
  t.hysteresis_std = Eigen::Vector3d(4e-6, 5e-6, 6e-6);
  t.samples = 360000;
  t.left_out = 12;
  t.warnings = {"w"};
  file.thermal[Sensor::gyroscope] = t;
  auto back = calibration_from_json(to_json(file), "c.json");
  ASSERT_TRUE(back) << back.error().message;
  ASSERT_TRUE(back->thermal[Sensor::gyroscope]);
  const ThermalCalibration& r = *back->thermal[Sensor::gyroscope];
  EXPECT_EQ(r.T_ref, t.T_ref);
  EXPECT_EQ(r.T_min, t.T_min);
  EXPECT_EQ(r.T_max, t.T_max);
  EXPECT_EQ(r.order, 2);
  EXPECT_EQ(r.coefficients, t.coefficients);
  EXPECT_EQ(r.coefficients_std, t.coefficients_std);
  for (std::size_t a = 0; a < 3; ++a) EXPECT_EQ(r.covariance[a], t.covariance[a]);
  EXPECT_TRUE(r.constant_is_bias);
  EXPECT_EQ(r.unit, "rad/s");
  EXPECT_EQ(r.residual_rms, t.residual_rms);
  EXPECT_EQ(r.noise_inflation, 1.25);
  EXPECT_EQ(*r.hysteresis, *t.hysteresis);
  EXPECT_EQ(*r.hysteresis_std, *t.hysteresis_std);
  EXPECT_EQ(r.samples, 360000u);
  EXPECT_EQ(r.left_out, 12u);
  EXPECT_EQ(r.warnings, t.warnings);
  EXPECT_EQ(r.bias(50.0), t.bias(50.0));

  const std::string wrong = R"({"thermal": {"gyroscope": {"T_ref": 40, "T_min": 20, "T_max": 60, "order": 2,
      "coefficients": [[0, 1e-4, 1e-6], [0, 1e-4], [0, 0, 0]]}}})";
  EXPECT_EQ(calibration_from_json(wrong, "c.json").error().message,
            "c.json: thermal.gyroscope.coefficients: axis y: expected 3 numbers (c0..c_order)");
  const std::string range = R"({"thermal": {"accelerometer": {"T_ref": 40, "T_min": 60, "T_max": 20, "order": 1,
      "coefficients": [[0, 1], [0, 1], [0, 1]]}}})";
  EXPECT_EQ(calibration_from_json(range, "c.json").error().message,
            "c.json: thermal.accelerometer: T_min 60 and T_max 20: expected T_min < T_max");
  const std::string kelvin = R"({"thermal": {"gyroscope": {"T_ref": 313, "T_min": 293, "T_max": 333, "order": 1,
      "coefficients": [[0, 1], [0, 1], [0, 1]]}}})";
  EXPECT_EQ(calibration_from_json(kelvin, "c.json").error().message,
            "c.json: thermal.gyroscope: temperature 313: expected deg C within -100 to 200");
  const std::string huge = R"({"thermal": {"gyroscope": {"T_ref": 40, "T_min": 20, "T_max": 60, "order": 3,
      "coefficients": [[0, 0, 0, 1e300], [0, 1, 0, 0], [0, 1, 0, 0]]}}})";
  EXPECT_NE(
      calibration_from_json(huge, "c.json")
          .error()
          .message.find("c.json: thermal.gyroscope.coefficients: the polynomial reaches 8e+303 within 20 to 60 deg C"),
      std::string::npos);
}

}  // namespace
}  // namespace triax::io
