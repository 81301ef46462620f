#include "fit/loss_rho.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "triax/sim/random.hpp"

namespace triax::detail {
namespace {

// Squared residuals from 1e-30 to 1e30, and at and about the loss's scale squared.
std::vector<double> squares(double scale, std::uint64_t seed) {
  sim::Random rng(seed);
  std::vector<double> s = {0.0, scale * scale, std::nextafter(scale * scale, 0.0),
                           std::nextafter(scale * scale, INFINITY), INFINITY};
  for (int k = 0; k < 20000; ++k) s.push_back(std::pow(10.0, rng.uniform(-30, 30)));
  for (int k = 0; k < 20000; ++k) s.push_back(scale * scale * rng.uniform(0.5, 2.0));
  return s;
}

void expect_same_bits(const LossRho& ours, const ceres::LossFunction& theirs, double scale) {
  for (const double s : squares(scale, 7)) {
    double a[3], b[3];
    ours(s, a);
    theirs.Evaluate(s, b);
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(a[k]), std::bit_cast<std::uint64_t>(b[k]))
          << "s = " << s << ", rho[" << k << "]: " << a[k] << " against Ceres' " << b[k];
    }
  }
}

TEST(LossRho, HuberIsCeresBitForBit) {
  for (const double scale : {1e-6, 0.0123, 1.0, 3.7, 250.0}) {
    expect_same_bits(LossRho(RobustLoss::huber, scale), ceres::HuberLoss(scale), scale);
    EXPECT_EQ(LossRho(RobustLoss::huber, scale).ceres() != nullptr, true);
  }
}

// Triggs' scaling of a Huber residual and its row is sqrt(rho'): the stretch-wise values
// must be Ceres' rho and the root of its rho', in stretches of any length up to the most.
TEST(LossRho, HuberStretchesAreCeresBitForBit) {
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  for (const double scale : {1e-6, 0.0123, 3.7}) {
    const LossRho ours(RobustLoss::huber, scale);
    const ceres::HuberLoss theirs(scale);
    std::vector<double> r;
    for (const double s : squares(scale, 11)) r.push_back(std::sqrt(s));
    r.push_back(-2 * scale);
    r.push_back(NAN);
    for (const Eigen::Index m : {Eigen::Index{1}, Eigen::Index{7}, LossRho::kMaxStretch}) {
      std::vector<double> rho0(r.size()), root(r.size());
      for (std::size_t first = 0; first < r.size(); first += static_cast<std::size_t>(m)) {
        const auto n = std::min<Eigen::Index>(m, static_cast<Eigen::Index>(r.size() - first));
        ours.huber_values(r.data() + first, n, rho0.data() + first, root.data() + first);
      }
      for (std::size_t i = 0; i < r.size(); ++i) {
        double rho[3];
        theirs.Evaluate(r[i] * r[i], rho);
        ASSERT_EQ(bits(rho0[i]), bits(rho[0])) << "r = " << r[i];
        ASSERT_EQ(bits(root[i]), bits(std::sqrt(rho[1]))) << "r = " << r[i];
      }
    }
  }
}

TEST(LossRho, CauchyIsCeres) {
  for (const double scale : {0.01, 2.5}) {
    expect_same_bits(LossRho(RobustLoss::cauchy, scale), ceres::CauchyLoss(scale), scale);
  }
}

TEST(LossRho, NoneIsTheSquare) {
  const LossRho none(RobustLoss::none, 3.0);
  EXPECT_TRUE(none.none());
  EXPECT_EQ(none.ceres(), nullptr);
  double rho[3];
  none(2.5, rho);
  EXPECT_EQ(rho[0], 2.5);
  EXPECT_EQ(rho[1], 1.0);
  EXPECT_EQ(rho[2], 0.0);
}

}  // namespace
}  // namespace triax::detail
