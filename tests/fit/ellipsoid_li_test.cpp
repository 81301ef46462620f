#include "triax/fit/ellipsoid_li.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "test_helpers.hpp"
#include "triax/quality/residuals.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

// A soft-iron matrix with semi-axes within +-soft and a hard-iron offset of length hard.
struct Distortion {
  Eigen::Matrix3d A_inv;
  Eigen::Vector3d b;
};
Distortion random_distortion(sim::Random& rng, double soft, double hard) {
  const Eigen::Matrix3d Q = rng.rotation().toRotationMatrix();
  const Eigen::Vector3d s(1 + rng.uniform(-soft, soft), 1 + rng.uniform(-soft, soft), 1 + rng.uniform(-soft, soft));
  // A rotation on the left too: the fit must not assume a symmetric distortion.
  const Eigen::Matrix3d R = rng.rotation().toRotationMatrix();
  return {R * Q * s.asDiagonal() * Q.transpose(), hard * rng.unit_vector()};
}

TEST(Li, RecoversANoiseFreeEllipsoidExactly) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    sim::Random rng(seed);
    const Distortion d = random_distortion(rng, 0.25, 150);
    const double H = 47.95;
    const Eigen::Matrix3Xd x = test::ellipsoid_points(rng, 300, d.A_inv, d.b, H, 0.0);
    for (bool center : {true, false}) {
      FitOptions o;
      o.center = center;
      o.reference = H;
      auto cal = fit_li(Sensor::magnetometer, x, o);
      ASSERT_TRUE(cal) << cal.error().message;
      const Eigen::Matrix3d A_true = d.A_inv.inverse();
      EXPECT_LT(test::metric_error(cal->A, A_true) / (A_true.transpose() * A_true).norm(), 1e-9) << seed;
      EXPECT_LT((cal->b - d.b).norm() / H, 1e-9) << seed;
      EXPECT_LT(cal->stats.norm_rms_after, 1e-9);
      EXPECT_LT((cal->A - cal->A.transpose()).norm(), 1e-12) << "li's A is symmetric";
    }
  }
}

TEST(Li, EstimatesTheFieldAsTheGeometricMeanSemiAxis) {
  sim::Random rng(11);
  const Eigen::Vector3d s(0.8, 1.1, 1.25);
  const Eigen::Matrix3Xd x = test::ellipsoid_points(rng, 200, s.asDiagonal(), Eigen::Vector3d(5, 6, 7), 2.0, 0.0);
  auto cal = fit_li(Sensor::magnetometer, x, {});
  ASSERT_TRUE(cal);
  EXPECT_TRUE(cal->reference_estimated);
  EXPECT_NEAR(cal->reference, 2.0 * std::cbrt(s.prod()), 1e-9);
  EXPECT_NEAR(cal->A.determinant(), 1.0, 1e-9);
}

// The paper's worst case with noise: the norm error after calibration is the noise
// itself, sigma |A_true^T n| / H radially for calibrated direction n.
TEST(Li, WorstCaseReachesTheNoiseFloor) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    auto simulation = sim::simulate(sim::worst_case(sim::Scenario::tumble, seed));
    ASSERT_TRUE(simulation);
    const Eigen::Matrix3Xd& x = *simulation->readings[Sensor::magnetometer];
    const Calibration& truth = *simulation->truth[Sensor::magnetometer];
    auto cal = fit_li(Sensor::magnetometer, x, {});
    ASSERT_TRUE(cal) << cal.error().message;
    const Eigen::Matrix3Xd h = apply(truth, x);
    double predicted = 0;
    for (Eigen::Index i = 0; i < h.cols(); ++i) {
      predicted += (truth.A.transpose() * h.col(i).normalized()).squaredNorm();
    }
    const double sigma = 0.2;  // the simulator's default magnetometer noise, uT
    predicted = sigma * std::sqrt(predicted / static_cast<double>(h.cols())) / truth.reference;
    EXPECT_NEAR(cal->stats.norm_rms_after / predicted, 1.0, 0.05) << seed;
    EXPECT_GT(cal->stats.norm_rms_before, 1.0);  // 150 uT offset on a 48 uT field
    // Centre: var = 3 sigma^2 / N per axis for a full sphere; 6 standard deviations,
    // with up to 25 % more for the soft iron.
    const double centre_sd = 1.25 * sigma * std::sqrt(3.0 / static_cast<double>(x.cols()));
    EXPECT_LT((cal->b - truth.b).cwiseAbs().maxCoeff(), 6 * centre_sd) << seed;
  }
}

TEST(Li, RefusesPlanarAndMotionlessData) {
  sim::Random rng(5);
  Eigen::Matrix3Xd circle(3, 500);
  for (int i = 0; i < 500; ++i) {
    const double a = 2 * 3.14159265358979 * i / 500.0;
    circle.col(i) = Eigen::Vector3d(20 * std::cos(a) + 30, 20 * std::sin(a) - 10, 40) + rng.normal3(0.2);
  }
  auto planar = fit_li(Sensor::magnetometer, circle, {});
  ASSERT_FALSE(planar);
  EXPECT_NE(planar.error().message.find("plane"), std::string::npos) << planar.error().message;
  const Eigen::Matrix3Xd still = Eigen::Vector3d(1, 2, 3).replicate(1, 100);
  auto none = fit_li(Sensor::magnetometer, still, {});
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("no motion"), std::string::npos) << none.error().message;
  auto few = fit_li(Sensor::magnetometer, circle.leftCols(5), {});
  ASSERT_FALSE(few);
  EXPECT_NE(few.error().message.find("only 5 samples"), std::string::npos);
}

}  // namespace
}  // namespace triax
