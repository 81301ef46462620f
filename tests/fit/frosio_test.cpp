#include "triax/fit/frosio.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "test_helpers.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

TEST(Frosio, ConvergesFromTheIdentityWhenCentred) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    auto simulation = sim::simulate(sim::worst_case(sim::Scenario::tumble, seed));
    ASSERT_TRUE(simulation);
    const Calibration& truth = *simulation->truth[Sensor::magnetometer];
    FitOptions o;
    o.reference = truth.reference;
    auto cal = fit_frosio(Sensor::magnetometer, *simulation->readings[Sensor::magnetometer], o);
    ASSERT_TRUE(cal) << cal.error().message;
    EXPECT_TRUE(cal->stats.converged);
    EXPECT_GT(cal->stats.iterations, 1);
    const double centre_sd =
        1.25 * 0.2 * std::sqrt(3.0 / static_cast<double>(simulation->readings[Sensor::magnetometer]->cols()));
    EXPECT_LT((cal->b - truth.b).cwiseAbs().maxCoeff(), 6 * centre_sd);
    EXPECT_LT(cal->stats.norm_rms_after, 1.25 * 0.2 / truth.reference) << seed;
  }
}

TEST(Frosio, NoiseFreeIsExact) {
  sim::Random rng(4);
  const Eigen::Matrix3d A_inv = Eigen::Vector3d(1.1, 0.9, 1.05).asDiagonal();
  const Eigen::Vector3d b(0.05, -0.03, 0.02);
  const Eigen::Matrix3Xd x = test::ellipsoid_points(rng, 400, A_inv, b, 1.0, 0.0);
  FitOptions o;
  o.reference = 1.0;
  o.center = false;
  auto cal = fit_frosio(Sensor::accelerometer, x, o);
  ASSERT_TRUE(cal) << cal.error().message;
  EXPECT_LT(test::metric_error(cal->A, A_inv.inverse()), 1e-9);
  EXPECT_LT((cal->b - b).norm(), 1e-9);
}

// The paper's Table 2: far from the answer (150 uT offset, no mean removal) Gauss-Newton
// from the identity fails, and that must be said, not returned as a calibration.
TEST(Frosio, ReportsNonConvergenceInsteadOfGarbage) {
  auto simulation = sim::simulate(sim::worst_case(sim::Scenario::tumble, 1));
  ASSERT_TRUE(simulation);
  FitOptions o;
  o.reference = simulation->truth[Sensor::magnetometer]->reference;
  o.center = false;
  auto cal = fit_frosio(Sensor::magnetometer, *simulation->readings[Sensor::magnetometer], o);
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("frosio did not converge"), std::string::npos) << cal.error().message;
}

}  // namespace
}  // namespace triax
