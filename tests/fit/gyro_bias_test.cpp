#include "triax/fit/gyro_bias.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "triax/fit/calibrate.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

TEST(GyroBias, IsTheStillMeanWithinTheNoise) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    sim::SimulationOptions o;
    o.scenario = sim::Scenario::six_position;
    o.seed = seed;
    auto simulation = sim::simulate(o);
    const io::Recording rec = sim::to_recording(*simulation);
    auto run = calibrate(rec, Sensor::gyroscope, {});
    ASSERT_TRUE(run) << run.error().message;
    const Calibration& cal = run->calibration;
    EXPECT_EQ(cal.method, "bias");
    EXPECT_EQ(cal.A, Eigen::Matrix3d::Identity());
    const double sd = o.gyro_noise / std::sqrt(static_cast<double>(cal.samples));
    EXPECT_LT((cal.b - simulation->truth[Sensor::gyroscope]->b).cwiseAbs().maxCoeff(), 6 * sd) << seed;
    ASSERT_TRUE(cal.b_std);
    EXPECT_NEAR(cal.b_std->mean() / sd, 1.0, 0.1);
  }
}

TEST(GyroBias, NeedsStillData) { EXPECT_FALSE(fit_gyro_bias(Eigen::Matrix3Xd::Zero(3, 10), {}, "rad/s")); }

}  // namespace
}  // namespace triax
