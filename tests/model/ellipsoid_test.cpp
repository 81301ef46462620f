#include "triax/model/ellipsoid.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include "triax/sim/random.hpp"

namespace triax::model {
namespace {

// Expanding (x - c)^T G (x - c) = C into quadric coefficients and back must return c and C.
TEST(Ellipsoid, CentreAndLevelFromTheQuadricAreTheRightOnes) {
  sim::Random rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Matrix3d R = rng.rotation().toRotationMatrix();
    const Eigen::Vector3d l(rng.uniform(0.5, 2), rng.uniform(0.5, 2), rng.uniform(0.5, 2));
    const Eigen::Matrix3d G = R * l.asDiagonal() * R.transpose();
    const Eigen::Vector3d c = rng.normal3(10.0);
    const double C = rng.uniform(0.1, 100);
    const double scale = rng.uniform(-3, 3);  // the quadric's overall scale and sign are free
    const Eigen::Matrix3d M = scale * G;
    const Eigen::Vector3d n = -scale * G * c;
    const double d = scale * (c.dot(G * c) - C);
    auto e = ellipsoid_from_quadric(M, n, d);
    ASSERT_TRUE(e) << e.error().message;
    EXPECT_LT((e->centre - c).norm(), 1e-9 * c.norm());
    EXPECT_NEAR(e->C / e->M(0, 0), C / G(0, 0), 1e-9 * C / G(0, 0));
    EXPECT_LT((e->unit_metric() - G / C).norm(), 1e-12 * (G / C).norm());
  }
}

TEST(Ellipsoid, IndefiniteQuadricIsRejected) {
  const Eigen::Matrix3d M = Eigen::Vector3d(1, -1, 1).asDiagonal();
  EXPECT_FALSE(ellipsoid_from_quadric(M, Eigen::Vector3d::Zero(), -1));
}

TEST(Ellipsoid, MatrixRoots) {
  Eigen::Matrix3d G;
  G << 4, 1, 0.5, 1, 3, 0.2, 0.5, 0.2, 2;
  const Eigen::Matrix3d S = sqrt_spd(G);
  EXPECT_LT((S * S - G).norm(), 1e-12);
  EXPECT_LT((S - S.transpose()).norm(), 1e-14);
  const Eigen::Matrix3d U = upper_cholesky(G);
  EXPECT_LT((U.transpose() * U - G).norm(), 1e-12);
  EXPECT_EQ(U(1, 0), 0.0);
  EXPECT_EQ(U(2, 0), 0.0);
  EXPECT_EQ(U(2, 1), 0.0);
}

}  // namespace
}  // namespace triax::model
