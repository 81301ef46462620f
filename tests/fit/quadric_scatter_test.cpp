#include "triax/fit/quadric_scatter.hpp"

#include <gtest/gtest.h>

#include "test_helpers.hpp"

namespace triax {
namespace {

Eigen::Matrix<double, 10, 1> row(const Eigen::Vector3d& u) {
  Eigen::Matrix<double, 10, 1> d;
  d << u.x() * u.x(), u.y() * u.y(), u.z() * u.z(), 2 * u.y() * u.z(), 2 * u.x() * u.z(), 2 * u.x() * u.y(), 2 * u.x(),
      2 * u.y(), 2 * u.z(), 1;
  return d;
}

// The streamed scatter about any origin and scale equals the direct sum of d d^T.
TEST(QuadricScatter, MatchesTheDirectSumForAnyOriginAndScale) {
  sim::Random rng(3);
  const Eigen::Matrix3Xd x =
      test::ellipsoid_points(rng, 500, Eigen::Matrix3d::Identity(), {32768, 32000, 33000}, 4000, 3);
  QuadricScatter streamed, one_by_one;
  streamed.add(x);
  for (Eigen::Index i = 0; i < x.cols(); ++i) one_by_one.add_sample(x.col(i));
  const Eigen::Vector3d mean = x.rowwise().mean();
  EXPECT_LT((streamed.mean() - mean).norm(), 1e-9);
  for (const Eigen::Vector3d& origin : {mean, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(32000, 32500, 33500)}) {
    const double scale = streamed.rms_radius(origin);
    Matrix10d direct = Matrix10d::Zero();
    for (Eigen::Index i = 0; i < x.cols(); ++i) {
      const auto d = row((x.col(i) - origin) / scale);
      direct += d * d.transpose();
    }
    EXPECT_LT((streamed.scatter(origin, scale) - direct).norm(), 1e-8 * direct.norm());
    EXPECT_LT((one_by_one.scatter(origin, scale) - direct).norm(), 1e-8 * direct.norm());
  }
}

}  // namespace
}  // namespace triax
