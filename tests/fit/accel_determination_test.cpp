// When a growing recording of still poses has said enough: judged after each pose as triax
// live judges it, 30 random poses become determined (the offset and scale then where the
// truth is, within their standard errors); poses that never have -z up are never determined
// and name that face; the predicted tilt error is what the calibration's errors give, and
// it is honest against the truth over many seeds.
#include "triax/fit/accel_determination.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "test_helpers.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

struct PoseRecording {
  io::Recording rec;
  Calibration truth;
  std::vector<std::pair<std::size_t, std::size_t>> still;
};

PoseRecording random_poses(std::uint64_t seed, int poses) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::multi_position;
  o.poses = poses;
  o.seed = seed;
  o.sensors[Sensor::gyroscope] = o.sensors[Sensor::magnetometer] = false;
  auto s = sim::simulate(o);
  EXPECT_TRUE(s) << s.error().message;
  PoseRecording p;
  p.rec.path = "poses";
  p.rec.t_ns = s->t_ns;
  p.rec.rate_hz = o.rate_hz;
  p.rec.sensors[Sensor::accelerometer] = *s->readings[Sensor::accelerometer];
  p.truth = *s->truth[Sensor::accelerometer];
  p.still = s->still;
  return p;
}

struct JudgedPoses {
  std::size_t poses;
  Expected<CalibrationRun> run;
  Determination determination;
};

// Calibrated and judged at the end of each still pose, as triax live does as rows arrive.
std::vector<JudgedPoses> judge_pose_by_pose(const PoseRecording& p) {
  const DeterminationLimits limits;
  FitHistory history(limits.settle_share);
  std::vector<JudgedPoses> out;
  for (const auto& [begin, end] : p.still) {
    const io::Recording rec = test::first_rows(p.rec, std::min(end + 50, p.rec.size()));
    auto run = calibrate(rec, Sensor::accelerometer, {});
    auto detection = detect_static(rec, {});
    const auto means =
        detection ? interval_means(detection->intervals, Sensor::accelerometer) : std::vector<Eigen::Vector3d>{};
    Determination d = judge_accel_determination(run, means, history, limits);
    if (run) history.add(means.size(), run->calibration);
    out.push_back({means.size(), std::move(run), std::move(d)});
  }
  return out;
}

TEST(AccelDetermination, ThirtyRandomPosesBecomeDeterminedWhereTheTruthIs) {
  const PoseRecording p = random_poses(11, 30);
  const auto judged = judge_pose_by_pose(p);
  const JudgedPoses* when = nullptr;
  for (const auto& j : judged) {
    if (j.determination.determined) {
      when = &j;
      break;
    }
    EXPECT_FALSE(j.determination.lacking.empty());
  }
  ASSERT_NE(when, nullptr) << judged.back().determination.lacking.front().message;
  EXPECT_GE(when->poses, 12u) << "the settling check needs a fit on 3/4 of the poses, and the norm fit 9";
  EXPECT_TRUE(when->determination.advice.empty()) << "nothing more to hold: " << when->determination.advice;
  const Calibration& cal = when->run->calibration;
  EXPECT_LE(predicted_tilt_error_deg(cal), DeterminationLimits{}.tilt_error_deg);
  // Four standard errors: beyond that, one in 16000 per parameter.
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(std::abs(cal.b[k] - p.truth.b[k]), 4 * (*cal.b_std)[k]) << k;
  }
  // Only A^T A is observable: compare the upper-triangular factor of the truth's.
  const Eigen::Matrix3d truth_upper = Eigen::LLT<Eigen::Matrix3d>(p.truth.A.transpose() * p.truth.A).matrixU();
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) {
      EXPECT_LE(std::abs(cal.A(i, j) - truth_upper(i, j)), 4 * (*cal.A_std)(i, j) + 1e-12) << i << j;
    }
  }
}

TEST(AccelDetermination, AFaceNeverUpIsNeverDeterminedAndIsNamed) {
  PoseRecording p = random_poses(5, 30);
  // Every sample with -z within 60 deg of up removed: no pose is nearer -z than another axis.
  const Eigen::Matrix3Xd& a = *p.rec.sensors[Sensor::accelerometer];
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < a.cols(); ++i) {
    if (p.truth.apply(a.col(i)).z() > -0.5) keep.push_back(i);
  }
  ASSERT_LT(keep.size(), static_cast<std::size_t>(a.cols()));
  io::Recording cut;
  cut.path = "cut";
  cut.rate_hz = p.rec.rate_hz;
  cut.sensors[Sensor::accelerometer] = Eigen::Matrix3Xd(a(Eigen::all, keep));
  for (Eigen::Index i : keep) cut.t_ns.push_back(p.rec.t_ns[static_cast<std::size_t>(i)]);
  auto run = calibrate(cut, Sensor::accelerometer, {});
  auto detection = detect_static(cut, {});
  ASSERT_TRUE(detection);
  const auto means = interval_means(detection->intervals, Sensor::accelerometer);
  ASSERT_GE(means.size(), 12u);
  const DeterminationLimits limits;
  FitHistory history(limits.settle_share);
  const Determination d = judge_accel_determination(run, means, history, limits);
  EXPECT_FALSE(d.determined);
  ASSERT_FALSE(d.lacking.empty());
  EXPECT_EQ(d.lacking.front().message, "no still pose with -z pointing up");
  EXPECT_EQ(d.advice, "rest it still with -z pointing up");
}

TEST(AccelDetermination, TooFewPosesSayWhyAndWhichToHoldNext) {
  const PoseRecording p = random_poses(2, 30);
  const io::Recording rec = test::first_rows(p.rec, p.still[3].second + 50);  // four poses
  auto run = calibrate(rec, Sensor::accelerometer, {});
  ASSERT_FALSE(run);
  auto detection = detect_static(rec, {});
  ASSERT_TRUE(detection);
  const auto means = interval_means(detection->intervals, Sensor::accelerometer);
  EXPECT_EQ(means.size(), 4u);
  const DeterminationLimits limits;
  const Determination d = judge_accel_determination(run, means, FitHistory(limits.settle_share), limits);
  EXPECT_FALSE(d.determined);
  EXPECT_NE(d.lacking.back().message.find("needs at least 9 still poses"), std::string::npos)
      << d.lacking.back().message;
  EXPECT_NE(d.advice.find("rest it still with "), std::string::npos) << d.advice;
  EXPECT_EQ(pose_advice({}), "hold it still, then turn it to another face and hold it still again");
}

// The formula on numbers worked by hand: an offset error across the face up tilts it by
// b_std / g; a scale error does not (it lies along gravity), a cross term does.
TEST(AccelDetermination, PredictedTiltErrorIsTheErrorsAcrossEachFace) {
  Calibration cal;
  cal.reference = 1.0;
  EXPECT_TRUE(std::isinf(predicted_tilt_error_deg(cal))) << "no errors: nothing is predicted";
  cal.A_std = Eigen::Matrix3d::Zero();
  cal.b_std = Eigen::Vector3d(0.001, 0.002, 0.003);
  const double rad = 180 / M_PI;
  // x up: the y and z errors across it; y up: x and z; z up: x and y.
  EXPECT_NEAR(predicted_tilt_error_deg(cal), std::hypot(0.002, 0.003) * rad, 1e-12);
  cal.b_std = Eigen::Vector3d::Zero();
  (*cal.A_std)(0, 0) = 0.01;  // along x when x is up: no tilt; across y and z up: none either
  EXPECT_NEAR(predicted_tilt_error_deg(cal), 0.0, 1e-15);
  (*cal.A_std)(0, 1) = 0.004;  // x's reading from y: tilts the face y up by 0.004
  EXPECT_NEAR(predicted_tilt_error_deg(cal), 0.004 * rad, 1e-12);
  cal.reference = 9.8;  // the same in m/s^2
  cal.A = Eigen::Matrix3d::Identity();
  EXPECT_NEAR(predicted_tilt_error_deg(cal), 0.004 * rad, 1e-12);
}

// Over 24 seeds, each fit's true tilt error (worst over the six faces) against its
// prediction: a 1-sigma figure per face, whose 2-D error exceeds twice it with probability
// at most 0.046 (one axis dominant), so the worst of three faces exceeds twice the worst
// prediction in at most 14 % of the seeds (union bound): P(more than 8 of 24) < 0.01. And not
// too cautious: the median ratio of a Rayleigh to its sigma is 0.83, the worst of three more.
TEST(AccelDetermination, PredictedTiltErrorIsHonest) {
  std::vector<double> ratios;
  int beyond_twice = 0;
  for (std::uint64_t seed = 100; seed < 124; ++seed) {
    const PoseRecording p = random_poses(seed, 16);
    auto run = calibrate(p.rec, Sensor::accelerometer, {});
    ASSERT_TRUE(run) << run.error().message;
    const Calibration& cal = run->calibration;
    const Eigen::Matrix3d truth_upper = Eigen::LLT<Eigen::Matrix3d>(p.truth.A.transpose() * p.truth.A).matrixU();
    double worst = 0.0;
    for (int k = 0; k < 3; ++k) {
      for (double sign : {1.0, -1.0}) {
        const Eigen::Vector3d up = sign * Eigen::Vector3d::Unit(k);
        const Eigen::Vector3d reading = p.truth.A.inverse() * up + p.truth.b;
        // The fit's frame is the sensor's x axis (A upper-triangular): the truth in that frame
        // is its own upper-triangular factor, U = R A for a rotation R.
        const Eigen::Vector3d fitted = cal.apply(reading).normalized();
        const Eigen::Vector3d truth = (truth_upper * (reading - p.truth.b)).normalized();
        worst = std::max(worst, std::acos(std::clamp(fitted.dot(truth), -1.0, 1.0)) * 180 / M_PI);
      }
    }
    const double predicted = predicted_tilt_error_deg(cal);
    ratios.push_back(worst / predicted);
    if (worst > 2 * predicted) ++beyond_twice;
  }
  EXPECT_LE(beyond_twice, 8);
  std::nth_element(ratios.begin(), ratios.begin() + 12, ratios.end());
  EXPECT_GE(ratios[12], 0.3);
}

}  // namespace
}  // namespace triax
