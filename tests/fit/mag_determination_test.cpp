// When a growing recording has said enough: fed block by block, a tumble over every
// orientation becomes determined (and its offset is then where the truth is); one that
// never covers the lower hemisphere never does, and says where to turn.
#include "triax/fit/mag_determination.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "triax/fit/mag_calibrator.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

struct Tumble {
  Eigen::Matrix3Xd x;
  Calibration truth;
};

Tumble tumble(std::uint64_t seed, bool upper_half_only) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::tumble;
  o.duration_s = 300;
  o.seed = seed;
  o.sensors[Sensor::accelerometer] = o.sensors[Sensor::gyroscope] = false;
  auto s = sim::simulate(o);
  EXPECT_TRUE(s) << s.error().message;
  Tumble t{*s->readings[Sensor::magnetometer], *s->truth[Sensor::magnetometer]};
  if (!upper_half_only) return t;
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < t.x.cols(); ++i) {
    if (t.truth.apply(t.x.col(i)).z() > 0) keep.push_back(i);
  }
  t.x = Eigen::Matrix3Xd(t.x(Eigen::all, keep));
  return t;
}

struct Judged {
  std::size_t samples;
  Expected<Calibration> fit;
  Determination determination;
};

// The calibrator fed `step` samples at a time, judged after each step as triax live judges.
std::vector<Judged> judge_as_it_grows(const Eigen::Matrix3Xd& x, Eigen::Index step) {
  MagCalibrator calibrator;
  const DeterminationLimits limits;
  FitHistory history(limits.settle_share);
  std::vector<Judged> out;
  for (Eigen::Index i = 0; i < x.cols(); i += step) {
    calibrator.add(x.middleCols(i, std::min(step, x.cols() - i)));
    auto fit = calibrator.finish();
    const Coverage seen = fit ? calibrator.coverage_under(*fit) : calibrator.running_coverage();
    Determination d = judge_determination(fit, calibrator.seen(), history, seen, limits);
    if (fit) history.add(calibrator.seen(), *fit);
    out.push_back({calibrator.seen(), std::move(fit), std::move(d)});
  }
  return out;
}

TEST(MagDetermination, ATumbleOverEveryOrientationBecomesDetermined) {
  for (std::uint64_t seed : {1, 2, 3}) {
    const Tumble t = tumble(seed, false);
    const auto judged = judge_as_it_grows(t.x, 1500);
    std::size_t first = judged.size();
    for (std::size_t k = 0; k < judged.size(); ++k) {
      if (judged[k].determination.determined) {
        first = k;
        break;
      }
    }
    ASSERT_LT(first, judged.size()) << "seed " << seed << ": never determined over " << t.x.cols() << " samples";
    // Long before the 5 minutes are over.
    EXPECT_LT(judged[first].samples, static_cast<std::size_t>(t.x.cols()) / 2) << "seed " << seed;
    const Calibration& fit = *judged[first].fit;
    const MagnetometerQuality& q = *fit.magnetometer_quality;
    EXPECT_GE(q.coverage, DeterminationLimits{}.coverage);
    EXPECT_LE(q.heading_error_deg, DeterminationLimits{}.heading_error_deg);
    EXPECT_TRUE(judged[first].determination.lacking.empty());
    // Determined means the offset is where its standard errors say: within 4.5 of them on
    // every axis (a chance of 2e-5 for three independent axes).
    for (int k = 0; k < 3; ++k) {
      EXPECT_LT(std::abs(fit.b[k] - t.truth.b[k]), 4.5 * (*fit.b_std)[k]) << "seed " << seed << " axis " << k;
    }
  }
}

TEST(MagDetermination, AMissingHemisphereIsNeverDeterminedAndIsNamed) {
  for (std::uint64_t seed : {1, 2}) {
    const Tumble t = tumble(seed, true);
    const auto judged = judge_as_it_grows(t.x, 1500);
    for (const auto& j : judged) {
      EXPECT_FALSE(j.determination.determined) << "seed " << seed << " at " << j.samples << " samples";
      EXPECT_NE(j.determination.advice.find("-z points along the field"), std::string::npos) << j.determination.advice;
    }
    // The fit itself calibrates: what is lacking is the coverage.
    ASSERT_TRUE(judged.back().fit) << judged.back().fit.error().message;
    ASSERT_FALSE(judged.back().determination.lacking.empty());
    EXPECT_NE(judged.back().determination.lacking.front().message.find("coverage"), std::string::npos)
        << judged.back().determination.lacking.front().message;
  }
}

TEST(MagDetermination, AFitThatFailsSaysWhyAndWhereToTurn) {
  const Tumble t = tumble(4, true);
  MagCalibrator calibrator;
  calibrator.add(t.x.leftCols(5));
  const auto fit = calibrator.finish();
  ASSERT_FALSE(fit);
  const auto d = judge_determination(fit, 5, FitHistory(0.75), calibrator.running_coverage(), {});
  EXPECT_FALSE(d.determined);
  ASSERT_EQ(d.lacking.size(), 1u);
  EXPECT_EQ(d.lacking.front().message, fit.error().message);
  EXPECT_NE(d.advice.find("a band around the sphere"), std::string::npos) << d.advice;  // nothing seen yet
}

TEST(MagDetermination, TheOffsetIsComparedWithTheFitOnTheFirstShare) {
  FitHistory history(0.75);
  for (std::size_t n = 1000; n <= 10000; n += 1000) {
    Calibration c;
    c.b = Eigen::Vector3d::Constant(static_cast<double>(n));
    history.add(n, c);
  }
  ASSERT_NE(history.earlier(10000), nullptr);
  EXPECT_EQ(history.earlier(10000)->samples, 7000u);
  EXPECT_EQ(history.earlier(10000)->fit.b.x(), 7000);
  EXPECT_EQ(history.earlier(12000)->samples, 9000u);  // the older ones are no longer kept, the needed are
  EXPECT_EQ(history.earlier(1000), nullptr);
  FitHistory empty(0.75);
  EXPECT_EQ(empty.earlier(5000), nullptr);
}

TEST(MagDetermination, LimitsOutOfRangeAreRefused) {
  DeterminationLimits l;
  EXPECT_TRUE(l.validate());
  l.coverage = 1.5;
  EXPECT_FALSE(l.validate());
  l = {};
  l.heading_error_deg = 0;
  EXPECT_FALSE(l.validate());
  l = {};
  l.settle_ratio = NAN;
  EXPECT_FALSE(l.validate());
  l = {};
  l.settle_share = 1;
  EXPECT_FALSE(l.validate());
  EXPECT_EQ(l.validate().error().message, "settling share 1: expected a share of the samples in (0, 1)");
}

}  // namespace
}  // namespace triax
