#include "triax/fit/thermal_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "triax/sim/thermal_simulator.hpp"

namespace triax {
namespace {

const ThermalCalibration& of(const ThermalFit& fit, Sensor s) {
  for (const auto& c : fit.sensors) {
    if (c.sensor == s) return c;
  }
  throw std::runtime_error("sensor not fitted");
}

// The largest |fitted - true| change of the bias from T_ref over the reported range, and the
// z-scores of that change at a few temperatures.
struct Recovery {
  double worst = 0.0;
  std::vector<double> z;
};

Recovery compare(const ThermalCalibration& fitted, const ThermalCalibration& truth) {
  Recovery r;
  for (int g = 0; g <= 100; ++g) {
    const double T = fitted.T_min + (fitted.T_max - fitted.T_min) * g / 100.0;
    const Eigen::Vector3d error = fitted.bias_change(T) - (truth.bias_change(T) - truth.bias_change(fitted.T_ref));
    r.worst = std::max(r.worst, error.cwiseAbs().maxCoeff());
    if (g % 25 == 0 && g != 50) {  // at T_ref the change is zero by construction
      const Eigen::Vector3d sd = fitted.bias_change_std(T);
      for (int k = 0; k < 3; ++k) r.z.push_back(error[k] / sd[k]);
    }
  }
  return r;
}

ThermalFit fit_or_die(const io::Recording& rec, const ThermalOptions& options = {}) {
  auto fit = fit_thermal(rec, {Sensor::accelerometer, Sensor::gyroscope}, options);
  if (!fit) throw std::runtime_error(fit.error().message);
  return std::move(*fit);
}

// The acceptance: 15 to 65 deg C over an hour at 100 Hz, cubic biases, white noise
// 0.002 per sample; the change recovered within 8e-5 g and 6e-5 rad/s everywhere.
TEST(ThermalFit, RecoversCubicBiasesOfAWarmUpAndCoolDown) {
  sim::ThermalSimulationOptions o;
  o.seed = 3;
  auto sim = sim::simulate_thermal(o);
  ASSERT_TRUE(sim) << sim.error().message;
  const ThermalFit fit = fit_or_die(sim->recording);
  EXPECT_EQ(fit.moving_samples, sim->recording.size() - fit.still_samples);
  EXPECT_LT(fit.moving_samples, sim->recording.size() / 100);  // the trims at the ends only
  const auto& accel = of(fit, Sensor::accelerometer);
  const auto& gyro = of(fit, Sensor::gyroscope);
  EXPECT_EQ(accel.order, 3) << accel.order_reason;
  EXPECT_EQ(gyro.order, 3) << gyro.order_reason;
  EXPECT_NEAR(accel.T_min, 15.0, 0.5);
  EXPECT_NEAR(accel.T_max, 65.0, 0.5);
  EXPECT_LT(compare(accel, sim->accel_thermal).worst, 8e-5);
  EXPECT_LT(compare(gyro, sim->gyro_thermal).worst, 6e-5);
  // The gyroscope's constant is its bias at T_ref; the accelerometer's holds gravity.
  EXPECT_TRUE(gyro.constant_is_bias);
  EXPECT_FALSE(accel.constant_is_bias);
  const Eigen::Vector3d true_gyro = sim->gyro_truth.b + sim->gyro_thermal.bias_change(gyro.T_ref);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(gyro.coefficients[static_cast<std::size_t>(k)][0], true_gyro[k],
                5 * gyro.coefficients_std[static_cast<std::size_t>(k)][0]);
  }
  // No lag in the simulation: warm-up and cool-down agree within their errors.
  ASSERT_TRUE(gyro.hysteresis);
  for (int k = 0; k < 3; ++k) EXPECT_LT((*gyro.hysteresis)[k], 5 * (*gyro.hysteresis_std)[k]);
  EXPECT_NEAR(gyro.noise_inflation, 1.0, 0.15);
}

// The errors are honest: over 20 seeds the z-scores of the recovered change have an RMS in 0.6..1.6.
TEST(ThermalFit, StandardErrorsAreHonest) {
  std::vector<double> z;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    sim::ThermalSimulationOptions o;
    o.seed = seed;
    auto sim = sim::simulate_thermal(o);
    ASSERT_TRUE(sim);
    const ThermalFit fit = fit_or_die(sim->recording);
    for (const auto& r : {compare(of(fit, Sensor::accelerometer), sim->accel_thermal),
                          compare(of(fit, Sensor::gyroscope), sim->gyro_thermal)}) {
      z.insert(z.end(), r.z.begin(), r.z.end());
    }
  }
  double sum = 0;
  for (double v : z) sum += v * v;
  const double rms = std::sqrt(sum / static_cast<double>(z.size()));
  EXPECT_GT(rms, 0.6);
  EXPECT_LT(rms, 1.6);
}

// The order test's false alarms: over 30 seeds of a linear truth (180 axes, each tested against
// two higher orders at the 0.001 level) about 0.4 sensors are expected taken for more; 4 or more
// happen by chance once in 2000 runs.
TEST(ThermalFit, ALineIsSeldomMistakenForMore) {
  int wrong = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    sim::ThermalSimulationOptions o;
    o.seed = seed;
    o.order = 1;
    o.duration_s = 1200;
    auto sim = sim::simulate_thermal(o);
    ASSERT_TRUE(sim);
    const ThermalFit fit = fit_or_die(sim->recording);
    for (const auto& c : fit.sensors) wrong += c.order != 1;
  }
  EXPECT_LE(wrong, 3);
}

TEST(ThermalFit, BumpsAreLeftOut) {
  sim::ThermalSimulationOptions o;
  o.seed = 7;
  o.duration_s = 1800;
  o.bumps = 5;
  auto sim = sim::simulate_thermal(o);
  ASSERT_TRUE(sim);
  const ThermalFit fit = fit_or_die(sim->recording);
  EXPECT_GT(fit.moving_samples, 5u * 200);  // each bump 2 s at 100 Hz
  EXPECT_GE(fit.intervals, 2u);
  // Tolerances of the hour-long run, scaled by the square root of the shorter run.
  EXPECT_LT(compare(of(fit, Sensor::accelerometer), sim->accel_thermal).worst, 8e-5 * std::sqrt(2.0));
  EXPECT_LT(compare(of(fit, Sensor::gyroscope), sim->gyro_thermal).worst, 6e-5 * std::sqrt(2.0));
}

// Why fit_thermal refuses a simulation ("not refused" where it does not).
std::string refusal(const sim::ThermalSimulationOptions& o, const std::vector<Sensor>& sensors) {
  auto sim = sim::simulate_thermal(o);
  if (!sim) return "the simulation failed: " + sim.error().message;
  auto fit = fit_thermal(sim->recording, sensors, {});
  return fit ? "not refused" : fit.error().message;
}

TEST(ThermalFit, RefusesTooNarrowARange) {
  sim::ThermalSimulationOptions o;
  o.T_peak = 22.0;
  o.duration_s = 600;
  const std::string why = refusal(o, {Sensor::gyroscope});
  EXPECT_NE(why.find("the still samples span 6."), std::string::npos) << why;
  EXPECT_NE(why.find("at least 10 deg C"), std::string::npos) << why;
}

TEST(ThermalFit, RefusesARecordingThatMovedThroughout) {
  sim::ThermalSimulationOptions o;
  o.moving = true;
  o.duration_s = 600;
  const std::string why = refusal(o, {Sensor::accelerometer, Sensor::gyroscope});
  EXPECT_NE(why.find("moved throughout"), std::string::npos) << why;
}

TEST(ThermalFit, RefusesATurnToAnotherOrientation) {
  sim::ThermalSimulationOptions o;
  o.duration_s = 1200;
  o.turn_at_s = 500.0;
  const std::string why = refusal(o, {Sensor::accelerometer});
  EXPECT_NE(why.find("turned or shifted"), std::string::npos) << why;
  // The gyroscope's bias does not depend on the orientation.
  EXPECT_EQ(refusal(o, {Sensor::gyroscope}), "not refused");
}

TEST(ThermalFit, RefusesARecordingWithoutTemperatures) {
  sim::ThermalSimulationOptions o;
  o.duration_s = 300;
  auto sim = sim::simulate_thermal(o);
  ASSERT_TRUE(sim);
  sim->recording.temperature.clear();
  auto fit = fit_thermal(sim->recording, {Sensor::gyroscope}, {});
  ASSERT_FALSE(fit);
  EXPECT_NE(fit.error().message.find("found no temperature column"), std::string::npos) << fit.error().message;
}

// Kelvin or raw counts are not deg C: refused, naming the sample, before any fit.
TEST(ThermalFit, RefusesTemperaturesThatAreNotDegreesCelsius) {
  sim::ThermalSimulationOptions o;
  o.duration_s = 300;
  auto sim = sim::simulate_thermal(o);
  ASSERT_TRUE(sim);
  for (double& T : sim->recording.temperature) T += 273.15;
  auto fit = fit_thermal(sim->recording, {Sensor::gyroscope}, {});
  ASSERT_FALSE(fit);
  EXPECT_NE(fit.error().message.find("sample 1 (at 0.000 s) has a temperature of 288.1"), std::string::npos)
      << fit.error().message;
  EXPECT_NE(fit.error().message.find("kelvin - 273.15"), std::string::npos) << fit.error().message;
}

TEST(ThermalFit, CorrectionFollowsTheStaticCalibrationsTemperature) {
  ThermalCalibration t;
  t.sensor = Sensor::accelerometer;
  t.T_ref = 40;
  t.T_min = 20;
  t.T_max = 60;
  t.constant_is_bias = false;
  t.coefficients = {std::vector<double>{1.0, 0.01}, std::vector<double>{0.0, 0.0}, std::vector<double>{0.0, 0.0}};
  EXPECT_DOUBLE_EQ(t.bias_change(50)[0], 0.1);
  EXPECT_DOUBLE_EQ(t.bias_change(90)[0], 0.2);                      // clamped to T_max
  EXPECT_DOUBLE_EQ(t.correction(50, false, std::nullopt)[0], 0.1);  // c0 is gravity: kept out
  EXPECT_DOUBLE_EQ(t.correction(50, true, 30.0)[0], 0.2);           // to the static fit's 30 deg C
  t.constant_is_bias = true;
  EXPECT_DOUBLE_EQ(t.correction(50, false, std::nullopt)[0], 1.1);
}

}  // namespace
}  // namespace triax
