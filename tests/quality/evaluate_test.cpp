#include "triax/quality/evaluate.hpp"

#include <gtest/gtest.h>

#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

TEST(Evaluate, TruthBringsTheErrorsDownToTheNoise) {
  sim::SimulationOptions o = sim::worst_case(sim::Scenario::six_position, 5);
  auto simulation = sim::simulate(o);
  ASSERT_TRUE(simulation);
  const io::Recording rec = sim::to_recording(*simulation);
  io::CalibrationFile truth;
  truth.sensors = simulation->truth;
  auto ev = evaluate(rec, truth, {});
  ASSERT_TRUE(ev) << ev.error().message;
  ASSERT_EQ(ev->sensors.size(), 3u);
  const SensorEvaluation& acc = ev->sensors[0];
  EXPECT_TRUE(acc.six_position);
  EXPECT_GT(*acc.before.overall_rms, 0.01);
  // Per axis the error after is the noise: sigma per axis.
  EXPECT_NEAR(acc.after.axis_rms->mean() / o.accel_noise, 1.0, 0.1);
  EXPECT_NEAR(*acc.after.overall_rms, std::sqrt(3.0) * o.accel_noise, 0.2 * o.accel_noise);
  const SensorEvaluation& gyro = ev->sensors[1];
  EXPECT_NEAR(gyro.after.still_rms.mean() / o.gyro_noise, 1.0, 0.1);
}

TEST(Compare, PaperTableTwoShape) {
  auto simulation = sim::simulate(sim::worst_case(sim::Scenario::tumble, 1));
  ASSERT_TRUE(simulation);
  const io::Recording rec = sim::to_recording(*simulation);
  auto cmp = compare_methods(rec, Sensor::magnetometer, {});
  ASSERT_TRUE(cmp) << cmp.error().message;
  EXPECT_TRUE(cmp->reference_estimated);
  // none + 4 methods (li, merayo, frosio, ml) x (without, with) mean removal.
  ASSERT_EQ(cmp->outcomes.size(), 9u);
  for (const auto& o : cmp->outcomes) {
    if (o.method == "frosio" && !o.centered) {
      EXPECT_FALSE(o.calibration) << "the paper's 'did not converge'";
    } else if (o.method != "none") {
      ASSERT_TRUE(o.calibration) << o.method << ": " << o.failure;
      EXPECT_LT(o.figures.norm_rms, 1.25 * 0.2 / 47.95) << o.method;
    }
  }
}

}  // namespace
}  // namespace triax
