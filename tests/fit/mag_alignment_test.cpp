#include "triax/fit/mag_alignment.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace triax {
namespace {

// Poses of random orientation: gravity's direction in the body ("up") and the field's
// direction as a magnetometer turned by R_true^T sees it, each with white noise.
struct Poses {
  std::vector<Eigen::Vector3d> up, field;
};

Poses simulate_poses(const Eigen::Matrix3d& R_true, double dip_deg, int n, double noise, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  const auto noisy_unit = [&](const Eigen::Vector3d& v) {
    return (v + noise * Eigen::Vector3d(normal(rng), normal(rng), normal(rng))).normalized().eval();
  };
  const double dip = dip_deg * M_PI / 180;
  const Eigen::Vector3d up_world(0, 0, 1), field_world(std::cos(dip), 0, -std::sin(dip));
  Poses p;
  for (int k = 0; k < n; ++k) {
    const Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
    const Eigen::Matrix3d world_to_body = q.normalized().toRotationMatrix();
    p.up.push_back(noisy_unit(world_to_body * up_world));
    p.field.push_back(noisy_unit(R_true.transpose() * world_to_body * field_world));
  }
  return p;
}

// The rotation's error about each axis of the accelerometer's frame (R = exp([e]x) R_true).
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_true) {
  const Eigen::AngleAxisd e(R * R_true.transpose());
  return e.angle() * e.axis();
}

// The standard errors hold whatever the rotation, also half a turn from the start (a
// magnetometer mounted upside down: angle-axis is at its worst near 180 deg) and where
// several of the 24 starts reach the same optimum.
TEST(MagAlignment, RotationErrorsMatchTheirStandardErrors) {
  std::mt19937_64 rng(7);
  const std::vector<Eigen::Matrix3d> mounts = {
      Eigen::Matrix3d::Identity(),
      Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(),
      (Eigen::AngleAxisd(M_PI, Eigen::Vector3d(1, 1, 0).normalized()) *
       Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix(),
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
  };
  double z2 = 0, dip_z2 = 0;
  int values = 0, trials = 0;
  for (const Eigen::Matrix3d& R_true : mounts) {
    for (int trial = 0; trial < 50; ++trial) {
      const Poses p = simulate_poses(R_true, 62.0, 40, 1e-3, rng);
      auto a = align_magnetometer(p.up, p.field);
      ASSERT_TRUE(a) << a.error().message;
      const Eigen::Vector3d e = rotation_error(a->R, R_true) * 180 / M_PI;
      for (int k = 0; k < 3; ++k) {
        ASSERT_GT(a->rotation_std_deg[k], 0);
        z2 += std::pow(e[k] / a->rotation_std_deg[k], 2);
        ++values;
      }
      dip_z2 += std::pow((a->dip_deg - 62.0) / a->dip_std_deg, 2);
      ++trials;
    }
  }
  // Mean z^2 over n values: 1 within 5 standard deviations sqrt(2 / n) of chance.
  EXPECT_NEAR(z2 / values, 1.0, 5 * std::sqrt(2.0 / values));
  EXPECT_NEAR(dip_z2 / trials, 1.0, 5 * std::sqrt(2.0 / trials));
}

}  // namespace
}  // namespace triax
