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

}  // namespace
}  // namespace triax
