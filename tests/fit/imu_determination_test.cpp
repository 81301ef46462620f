// When a growing IMU recording has said enough: judged at the end of each pose as triax live
// judges it, the issue's IMU scenario (30 s rest, then poses joined by turns) becomes
// determined, with every parameter then within four standard errors of the truth; a
// gyroscope's predicted rate error is what its standard errors give, worked by hand.
#include "triax/fit/imu_determination.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "test_helpers.hpp"
#include "triax/model/ellipsoid.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

TEST(ImuDetermination, TheIssuesScenarioBecomesDeterminedWhereTheTruthIs) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::imu;
  o.seed = 3;
  o.init_static_s = 30;
  o.gyro_scale = 0.03;
  o.gyro_misalignment = 0.01;
  o.sensors[Sensor::magnetometer] = false;
  auto s = sim::simulate(o);
  ASSERT_TRUE(s) << s.error().message;
  const io::Recording rec = sim::to_recording(*s);
  const DeterminationLimits limits;
  FitHistory history(limits.settle_share);
  std::optional<ImuCalibration> when;
  std::string last;
  for (std::size_t k = 1; k < s->still.size() && !when; ++k) {  // the first still range is the rest
    const io::Recording part = test::first_rows(rec, std::min(s->still[k].second + 50, rec.size()));
    auto imu = calibrate_imu(part, {});
    const auto means = imu ? interval_means(imu->poses, Sensor::accelerometer) : std::vector<Eigen::Vector3d>{};
    const Determination d = judge_imu_determination(imu, means, history, limits);
    if (imu) history.add(means.size(), imu->accelerometer);
    last = d.lacking.empty() ? "" : d.lacking.front().message;
    if (d.determined) when = *imu;
  }
  ASSERT_TRUE(when) << last;
  EXPECT_LT(when->poses.size(), s->still.size() - 1) << "determined before the recording ended";
  EXPECT_LE(predicted_rate_error(when->gyroscope), limits.rate_error);
  // In the calibration's frame (the accelerometer's upper-triangular factor of A^T A), four
  // standard errors: beyond that, one in 16000 per parameter.
  const Calibration &ta = *s->truth[Sensor::accelerometer], &tg = *s->truth[Sensor::gyroscope];
  const Calibration &a = when->accelerometer, &g = when->gyroscope;
  ASSERT_TRUE(a.A_std && a.b_std && g.A_std);
  const Eigen::Matrix3d U = model::upper_cholesky(ta.A.transpose() * ta.A);
  const Eigen::Matrix3d G = U * ta.A.inverse() * tg.A;
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(std::abs(a.b[i] - ta.b[i]), 4 * (*a.b_std)[i]) << i;
    for (int j = 0; j < 3; ++j) {
      if (j >= i) {
        EXPECT_LE(std::abs(a.A(i, j) - U(i, j)), 4 * (*a.A_std)(i, j)) << i << j;
      }
      EXPECT_LE(std::abs(g.A(i, j) - G(i, j)), 4 * (*g.A_std)(i, j)) << i << j;
    }
  }
}

// At rate w about axis k the error of A (x - b) is dA A^-1 w e_k: with A = s I, row i of it is
// sum_j A_std(i,j) w delta_jk / s, relative to w: the column k of A_std over s.
TEST(ImuDetermination, PredictedRateErrorIsTheColumnOfTheErrors) {
  Calibration g;
  EXPECT_TRUE(std::isinf(predicted_rate_error(g)));
  g.A = 2.0 * Eigen::Matrix3d::Identity();
  g.A_std = Eigen::Matrix3d::Zero();
  (*g.A_std)(0, 1) = 0.006;
  (*g.A_std)(2, 1) = 0.008;
  (*g.A_std)(0, 2) = 0.004;
  EXPECT_EQ(worst_rate_axis(g), 1);
  EXPECT_NEAR(predicted_rate_error(g), std::hypot(0.006, 0.008) / 2, 1e-15);
}

TEST(ImuDetermination, AFailedFitSaysWhyAndWhatToDo) {
  const DeterminationLimits limits;
  const Determination d =
      judge_imu_determination(Error{"rec: no initial still period"}, {}, FitHistory(limits.settle_share), limits);
  EXPECT_FALSE(d.determined);
  EXPECT_EQ(d.lacking.back().message, "rec: no initial still period");
  EXPECT_EQ(d.advice, "hold it still, then turn it to another face and hold it still again");
}

TEST(ImuDetermination, ARateErrorLimitOutOfRangeIsRefused) {
  DeterminationLimits limits;
  limits.rate_error = 0;
  EXPECT_FALSE(limits.validate());
  limits.rate_error = NAN;
  EXPECT_FALSE(limits.validate());
}

}  // namespace
}  // namespace triax
