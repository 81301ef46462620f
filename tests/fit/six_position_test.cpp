#include "triax/fit/six_position.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "triax/fit/calibrate.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

// The case: 0.002 g noise, 3 s per pose at 100 Hz. A(j,k) and b_k are set by
// the difference and the sum of the +k and -k pose means, so their standard deviation
// is sigma / sqrt(2 N) with N samples per pose; allow 6 of them (and the 1e-3).
TEST(SixPosition, RecoversTruthWithinTheNoise) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    sim::SimulationOptions o;
    o.scenario = sim::Scenario::six_position;
    o.seed = seed;
    auto simulation = sim::simulate(o);
    ASSERT_TRUE(simulation);
    const io::Recording rec = sim::to_recording(*simulation);
    auto det = detect_static(rec, {});
    ASSERT_TRUE(det);
    ASSERT_EQ(det->intervals.size(), 6u);
    std::size_t n_min = det->intervals.front().size();
    for (const auto& iv : det->intervals) n_min = std::min(n_min, iv.size());
    FitOptions fit;
    fit.reference = 1.0;
    auto cal = fit_six_position(rec[Sensor::accelerometer], det->intervals, fit);
    ASSERT_TRUE(cal) << cal.error().message;
    const double sd = o.accel_noise / std::sqrt(2.0 * static_cast<double>(n_min));
    const double tol = std::min(6 * sd, 1e-3);
    const Calibration& truth = *simulation->truth[Sensor::accelerometer];
    EXPECT_LT((cal->A - truth.A).cwiseAbs().maxCoeff(), tol) << "seed " << seed;
    EXPECT_LT((cal->b - truth.b).cwiseAbs().maxCoeff(), tol) << "seed " << seed;
    ASSERT_TRUE(cal->A_std);
    // The reported standard errors are of the same size as the derived ones.
    EXPECT_NEAR(cal->A_std->diagonal().mean() / sd, 1.0, 0.5);
    // b_k = (m+ + m-) / 2 along k, in raw units: sigma / sqrt(2 N) over A's scale (near 1).
    ASSERT_TRUE(cal->b_std);
    EXPECT_NEAR(cal->b_std->mean() / sd, 1.0, 0.5);
    EXPECT_EQ(cal->method, "six-position");
    EXPECT_EQ(cal->intervals, 6u);
    EXPECT_TRUE(cal->warnings.empty());
    // After calibration the still samples sit at +-g up to the noise.
    EXPECT_LT(cal->stats.axis_rms_after->maxCoeff(), 1.1 * o.accel_noise);
  }
}

TEST(SixPosition, NamesTheMissingDirections) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::six_position;
  o.poses = 6;
  auto simulation = sim::simulate(o);
  const io::Recording rec = sim::to_recording(*simulation);
  auto det = detect_static(rec, {});
  ASSERT_TRUE(det);
  // Drop the -z and +x poses (the 2nd and 3rd): four intervals are not enough.
  std::vector<StaticInterval> four = det->intervals;
  four.erase(four.begin() + 1, four.begin() + 3);
  four.push_back(four.back());
  four.push_back(four.back());
  auto cal = fit_six_position(rec[Sensor::accelerometer], four, {});
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("no still pose shows +x, -z"), std::string::npos) << cal.error().message;
  std::vector<StaticInterval> two(det->intervals.begin(), det->intervals.begin() + 2);
  EXPECT_NE(fit_six_position(rec[Sensor::accelerometer], two, {}).error().message.find("found 2 still intervals"),
            std::string::npos);
}

TEST(SixPosition, AxisAssignmentWorksOnOffsetRawCounts) {
  // Raw unsigned counts: +-4000 about 32768.
  std::vector<Eigen::Vector3d> means;
  for (int d = 0; d < 6; ++d) {
    Eigen::Vector3d m = Eigen::Vector3d::Constant(32768);
    m[d / 2] += d % 2 == 0 ? 4000 : -4000;
    means.push_back(m);
  }
  const AxisAssignment a = assign_axes(means);
  EXPECT_TRUE(is_six_position(a));
  for (int d = 0; d < 6; ++d) EXPECT_EQ(a.direction[static_cast<std::size_t>(d)], d);
}

// A gravity of -9.81 or NaN is refused with the value, not taken as 1 g as it once was.
TEST(SixPosition, AGravityOutOfRangeIsRefusedNotRepaired) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::six_position;
  auto s = sim::simulate(o);
  ASSERT_TRUE(s) << s.error().message;
  const io::Recording rec = sim::to_recording(*s);
  for (double g : {-9.81, std::nan("")}) {
    CalibrateOptions co;
    co.fit.reference = g;
    auto run = calibrate(rec, Sensor::accelerometer, co);
    ASSERT_FALSE(run) << g;
    EXPECT_EQ(run.error().message.find(fmt::format("the reference magnitude {} (gravity or field)", g)), 0u)
        << run.error().message;
  }
  CalibrateOptions co;
  co.fit.reference = 0;  // the default, 1 g
  ASSERT_TRUE(calibrate(rec, Sensor::accelerometer, co));
}

}  // namespace
}  // namespace triax
