#include "triax/fit/quadric_scatter.hpp"

#include <gtest/gtest.h>

#include <array>
#include <vector>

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

// The power sums as they were first taken (Eigen's reductions over blocks of 256 powers), the
// bits the running fit of MagCalibrator, and so which samples it keeps, depend on.
std::array<double, 35> sums_by_eigen(const Eigen::Matrix3Xd& x, const std::vector<Eigen::Index>& cuts) {
  using Row = Eigen::Array<double, 1, 256>;
  std::array<double, 35> sums{};
  const Eigen::Vector3d shift = x.col(0);
  for (std::size_t piece = 0; piece + 1 < cuts.size(); ++piece) {
    for (Eigen::Index first = cuts[piece]; first < cuts[piece + 1]; first += 256) {
      const Eigen::Index m = std::min<Eigen::Index>(256, cuts[piece + 1] - first);
      Row pu[5], pv[5], pw[5];
      for (Row* p : {pu, pv, pw}) {
        p[0].setOnes();
        for (int k = 1; k < 5; ++k) p[k].setZero();
      }
      for (Eigen::Index t = 0; t < m; ++t) {
        pu[1][t] = x(0, first + t) - shift.x();
        pv[1][t] = x(1, first + t) - shift.y();
        pw[1][t] = x(2, first + t) - shift.z();
      }
      for (int p = 2; p < 5; ++p) pu[p] = pu[p - 1] * pu[1], pv[p] = pv[p - 1] * pv[1], pw[p] = pw[p - 1] * pw[1];
      int index = 0;
      for (int a = 0; a <= 4; ++a) {
        for (int b = 0; a + b <= 4; ++b) {
          const Row uv = pu[a] * pv[b];
          for (int c = 0; a + b + c <= 4; ++c) {
            sums[static_cast<std::size_t>(index++)] += a + b + c == 0 ? static_cast<double>(m) : (uv * pw[c]).sum();
          }
        }
      }
    }
  }
  return sums;
}

// Added in pieces of any length (a block, a tail, pieces shorter than a block), the power sums
// are those bits, each of the 35.
TEST(QuadricScatter, PowerSumsAreThoseOfEigensReductionsBitForBit) {
  sim::Random rng(8);
  const Eigen::Matrix3Xd x = test::ellipsoid_points(rng, 5000, Eigen::Matrix3d::Identity(), {20, -5, 40}, 48, 0.3);
  const std::vector<Eigen::Index> cuts = {0, 1, 256, 300, 301, 1000, 3333, 5000};
  QuadricScatter s;
  for (std::size_t piece = 0; piece + 1 < cuts.size(); ++piece)
    s.add(x.middleCols(cuts[piece], cuts[piece + 1] - cuts[piece]));
  const auto expected = sums_by_eigen(x, cuts);
  EXPECT_EQ(s.count(), 5000u);
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_EQ(s.power_sums()[k], expected[k]) << k;
}

}  // namespace
}  // namespace triax
