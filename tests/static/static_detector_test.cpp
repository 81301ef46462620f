#include "triax/static/static_detector.hpp"

#include <gtest/gtest.h>

#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

// Every detected interval lies inside a true still pose and covers most of it.
TEST(StaticDetector, FindsTheSimulatedPoses) {
  for (std::uint64_t seed : {1, 2, 3}) {
    sim::SimulationOptions o;
    o.scenario = sim::Scenario::multi_position;
    o.seed = seed;
    o.poses = 12;
    auto simulation = sim::simulate(o);
    ASSERT_TRUE(simulation);
    const io::Recording rec = sim::to_recording(*simulation);
    StaticOptions options;
    auto det = detect_static(rec, options);
    ASSERT_TRUE(det) << det.error().message;
    ASSERT_EQ(det->intervals.size(), simulation->still.size()) << "seed " << seed;
    for (std::size_t k = 0; k < det->intervals.size(); ++k) {
      const auto& found = det->intervals[k];
      const auto [begin, end] = simulation->still[k];
      EXPECT_GE(found.begin, begin);
      EXPECT_LE(found.end, end);
      // Lost at most a trim and a little of the smooth start of each move at both ends.
      const auto lost = (found.begin - begin) + (end - found.end);
      EXPECT_LT(lost, static_cast<std::size_t>(0.6 * o.rate_hz)) << "seed " << seed << " pose " << k;
    }
  }
}

TEST(StaticDetector, UsesAnInitialStillPeriodForTheNoiseLevel) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::imu;
  o.init_static_s = 20;
  o.poses = 10;
  auto simulation = sim::simulate(o);
  ASSERT_TRUE(simulation);
  auto det = detect_static(sim::to_recording(*simulation), {});
  ASSERT_TRUE(det);
  ASSERT_TRUE(det->initial);
  EXPECT_NEAR(static_cast<double>(det->initial->second) / o.rate_hz, 20.0, 0.5);
  EXPECT_EQ(det->noise_source, "initial still period");
  // Accelerometer noise variance summed over axes: 3 sigma^2 (A near I).
  const double expected = 3 * o.accel_noise * o.accel_noise;
  EXPECT_NEAR(det->noise_variance[0] / expected, 1.0, 0.15);
  EXPECT_EQ(det->intervals.size(), 10u);
}

TEST(StaticDetector, MinStaticDropsShortPoses) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::multi_position;
  o.poses = 10;
  o.pose_s = 1.5;
  auto simulation = sim::simulate(o);
  StaticOptions options;
  options.min_static_s = 2.0;
  auto det = detect_static(sim::to_recording(*simulation), options);
  ASSERT_TRUE(det);
  EXPECT_EQ(det->intervals.size(), 0u);
}

TEST(StaticDetector, NeedsARate) {
  io::Recording rec;
  rec.path = "r.csv";
  rec.sensors[0] = Eigen::Matrix3Xd::Zero(3, 100);
  EXPECT_EQ(detect_static(rec, {}).error().message, "r.csv: no time column and no sample rate: give --rate HZ");
}

}  // namespace
}  // namespace triax
