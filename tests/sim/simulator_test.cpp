#include "triax/sim/simulator.hpp"

#include <gtest/gtest.h>

#include "triax/quality/residuals.hpp"
#include "triax/sim/random.hpp"

namespace triax::sim {
namespace {

TEST(Simulator, SameSeedSameRecordingOtherSeedOtherRecording) {
  SimulationOptions o;
  o.scenario = Scenario::imu;
  o.init_static_s = 5;
  o.poses = 5;
  auto a = simulate(o), b = simulate(o);
  o.seed = 2;
  auto c = simulate(o);
  ASSERT_TRUE(a && b && c);
  EXPECT_EQ(*a->readings[Sensor::accelerometer], *b->readings[Sensor::accelerometer]);
  EXPECT_EQ(*a->readings[Sensor::magnetometer], *b->readings[Sensor::magnetometer]);
  EXPECT_NE(*a->readings[Sensor::accelerometer], *c->readings[Sensor::accelerometer]);
}

// A known draw pins the generator: any change to it changes every test's data.
TEST(Simulator, GeneratorIsPinned) {
  Random rng(42);
  EXPECT_EQ(rng.next(), 0x15780b2e0c2ec716ull);
}

// Without noise the truth turns the readings into exactly g and H in magnitude.
TEST(Simulator, TruthInvertsTheSensorModel) {
  for (Scenario s : {Scenario::six_position, Scenario::multi_position, Scenario::tumble, Scenario::imu}) {
    SimulationOptions o = worst_case(s, 3);
    o.accel_noise = o.gyro_noise = o.mag_noise = 0;
    o.gravity = 9.80665;
    auto sim = simulate(o);
    ASSERT_TRUE(sim) << sim.error().message;
    EXPECT_LT(norm_rms(*sim->readings[Sensor::magnetometer], *sim->truth[Sensor::magnetometer]), 1e-12);
    // At rest the accelerometer reads g exactly.
    for (auto [begin, end] : sim->still) {
      const Eigen::Matrix3Xd a = sim->readings[Sensor::accelerometer]->middleCols(
          static_cast<Eigen::Index>(begin), static_cast<Eigen::Index>(end - begin));
      EXPECT_LT(norm_rms(a, *sim->truth[Sensor::accelerometer]), 1e-12);
      const Eigen::Matrix3Xd w = apply(*sim->truth[Sensor::gyroscope],
                                       sim->readings[Sensor::gyroscope]->middleCols(
                                           static_cast<Eigen::Index>(begin), static_cast<Eigen::Index>(end - begin)));
      EXPECT_LT(w.cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(Simulator, RejectsNonsenseOptions) {
  SimulationOptions o;
  o.rate_hz = -1;
  EXPECT_FALSE(simulate(o));
  o = SimulationOptions{};
  o.soft_iron = 0.95;
  EXPECT_FALSE(simulate(o));
}

TEST(Simulator, OptionsOutOfRangeAreRefusedByValidate) {
  EXPECT_TRUE(SimulationOptions{}.validate());
  SimulationOptions o;
  o.rate_hz = 0;
  EXPECT_EQ(o.validate().error().message, "rate 0 Hz: expected 0 < rate <= 1e6");
  o = {};
  o.soft_iron = 0.95;
  EXPECT_EQ(o.validate().error().message, "soft iron must be in [0, 0.9)");
  EXPECT_EQ(simulate(o).error().message, "soft iron must be in [0, 0.9)");
}

}  // namespace
}  // namespace triax::sim
