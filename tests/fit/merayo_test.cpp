#include "triax/fit/merayo.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "test_helpers.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

TEST(Merayo, RecoversANoiseFreeEllipsoidExactly) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    sim::Random rng(seed);
    Eigen::Matrix3d A_inv = Eigen::Matrix3d::Identity();
    for (int k = 0; k < 9; ++k) A_inv(k / 3, k % 3) += rng.uniform(-0.2, 0.2);
    const Eigen::Vector3d b = 100 * rng.unit_vector();
    const Eigen::Matrix3Xd x = test::ellipsoid_points(rng, 5000, A_inv, b, 50.0, 0.0);
    FitOptions o;
    o.reference = 50.0;
    auto cal = fit_merayo(Sensor::magnetometer, x, o);
    ASSERT_TRUE(cal) << cal.error().message;
    const Eigen::Matrix3d A_true = A_inv.inverse();
    EXPECT_LT(test::metric_error(cal->A, A_true) / (A_true.transpose() * A_true).norm(), 1e-9);
    EXPECT_LT((cal->b - b).norm(), 1e-7);
    EXPECT_EQ(cal->A(1, 0), 0.0) << "upper-triangular";
  }
}

TEST(Merayo, WorstCaseTumbleIsNearTheNoiseFloor) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    auto simulation = sim::simulate(sim::worst_case(sim::Scenario::tumble, seed));
    ASSERT_TRUE(simulation);
    auto cal = fit_merayo(Sensor::magnetometer, *simulation->readings[Sensor::magnetometer], {});
    ASSERT_TRUE(cal) << cal.error().message;
    // Radial noise 0.2 uT on a 48 uT field, up to 25 % more through the soft iron.
    EXPECT_LT(cal->stats.norm_rms_after, 1.25 * 0.2 / 47.95);
    const double centre_sd =
        1.25 * 0.2 * std::sqrt(3.0 / static_cast<double>(simulation->readings[Sensor::magnetometer]->cols()));
    EXPECT_LT((cal->b - simulation->truth[Sensor::magnetometer]->b).cwiseAbs().maxCoeff(), 6 * centre_sd) << seed;
  }
}

}  // namespace
}  // namespace triax
