#include "triax/static/static_detector.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

// With the gyroscope as well, every detected interval lies inside a true still pose
// and covers most of it.
TEST(StaticDetector, FindsTheSimulatedPosesWithTheGyroscope) {
  for (std::uint64_t seed : {1, 2, 3}) {
    sim::SimulationOptions o;
    o.scenario = sim::Scenario::multi_position;
    o.seed = seed;
    o.poses = 12;
    auto simulation = sim::simulate(o);
    ASSERT_TRUE(simulation);
    const io::Recording rec = sim::to_recording(*simulation);
    StaticOptions options;
    options.use_gyro = true;
    auto det = detect_static(rec, options);
    ASSERT_TRUE(det) << det.error().message;
    ASSERT_EQ(det->intervals.size(), simulation->still.size()) << "seed " << seed;
    for (std::size_t k = 0; k < det->intervals.size(); ++k) {
      const auto& found = det->intervals[k];
      const auto [begin, end] = simulation->still[k];
      EXPECT_GE(found.begin, begin);
      EXPECT_LE(found.end, end);
      // Lost at most the trims and a little of the smooth start of each move.
      const auto lost = (found.begin - begin) + (end - found.end);
      EXPECT_LT(lost, static_cast<std::size_t>(0.8 * o.rate_hz)) << "seed " << seed << " pose " << k;
    }
  }
}

// The accelerometer alone cannot see the part of a turn about gravity, so an interval
// may reach a little into a move; what it must get right is gravity's reading.
TEST(StaticDetector, AccelerometerIntervalsReadTheTruePoses) {
  for (std::uint64_t seed : {1, 2, 3}) {
    sim::SimulationOptions o;
    o.scenario = sim::Scenario::multi_position;
    o.seed = seed;
    o.poses = 12;
    auto simulation = sim::simulate(o);
    const io::Recording rec = sim::to_recording(*simulation);
    auto det = detect_static(rec, {});
    ASSERT_TRUE(det) << det.error().message;
    ASSERT_EQ(det->intervals.size(), simulation->still.size()) << "seed " << seed;
    for (std::size_t k = 0; k < det->intervals.size(); ++k) {
      const auto& found = det->intervals[k];
      const auto [begin, end] = simulation->still[k];
      const std::size_t overlap = std::min(found.end, end) - std::max(found.begin, begin);
      EXPECT_GT(overlap, (end - begin) * 7 / 10) << "seed " << seed << " pose " << k;
      const Eigen::Vector3d truth = interval_mean(rec[Sensor::accelerometer], begin, end);
      const double sd = o.accel_noise / std::sqrt(static_cast<double>(found.size()));
      EXPECT_LT((*found.mean[Sensor::accelerometer] - truth).cwiseAbs().maxCoeff(), 6 * sd)
          << "seed " << seed << " pose " << k;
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
  EXPECT_NEAR(det->noise_variance[Sensor::accelerometer] / expected, 1.0, 0.15);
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
  rec.sensors[Sensor::accelerometer] = Eigen::Matrix3Xd::Zero(3, 100);
  const Error e = detect_static(rec, {}).error();
  EXPECT_EQ(e.message.rfind("r.csv: no time column and no sample rate: give ", 0), 0u) << e.message;
  EXPECT_TRUE(test::mentions(e, "LoadOptions::rate_hz", "HZ")) << e.message;
}

}  // namespace
}  // namespace triax
