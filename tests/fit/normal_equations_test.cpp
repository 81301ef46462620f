#include "fit/normal_equations.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "core/has_avx2.hpp"
#include "triax/sim/random.hpp"

namespace triax::detail {
namespace {

// x . y as the header defines it: lane l adds x_i y_i for i = l (mod 4) in order, then
// (l0 + l2) + (l1 + l3).
double four_lane_dot(const double* x, const double* y, Eigen::Index rows) {
  double lane[4] = {0, 0, 0, 0};
  for (Eigen::Index i = 0; i < rows; ++i) {
    const volatile double product = x[i] * y[i];
    lane[i % 4] += product;
  }
  return (lane[0] + lane[2]) + (lane[1] + lane[3]);
}

struct Problem {
  Eigen::MatrixXd J;
  Eigen::VectorXd r, w;
};
Problem random_problem(Eigen::Index rows, int n, std::uint64_t seed) {
  sim::Random rng(seed);
  Problem p{Eigen::MatrixXd(rows, n), Eigen::VectorXd(rows), Eigen::VectorXd(rows)};
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (int k = 0; k < n; ++k) p.J(i, k) = rng.normal() * (1 + k);
    p.r[i] = rng.normal();
    p.w[i] = rng.uniform(0.0, 2.0);
  }
  return p;
}

std::vector<bool> paths() {
  std::vector<bool> out = {false};
  if (has_avx2()) out.push_back(true);
  return out;
}

// Every entry is the four-lane dot of its columns, bit for bit, with SSE2 and with AVX2, for
// row counts across the 1024-row passes and the four-row tail, and 1..12 parameters.
TEST(NormalEquations, EveryEntryIsTheFourLaneDotOnEveryPath) {
  std::uint64_t seed = 1;
  for (Eigen::Index rows : {1, 3, 4, 7, 1023, 1024, 1029, 5000}) {
    for (int n : {1, 4, 6, 8, 9, 12}) {
      const Problem p = random_problem(rows, n, seed++);
      for (bool avx2 : paths()) {
        Eigen::MatrixXd JtJ;
        Eigen::VectorXd Jtr;
        normal_equations(p.J, p.r, JtJ, Jtr, avx2);
        ASSERT_EQ(JtJ.rows(), n);
        ASSERT_EQ(Jtr.size(), n);
        for (int a = 0; a < n; ++a) {
          EXPECT_EQ(Jtr[a], four_lane_dot(p.J.col(a).data(), p.r.data(), rows)) << rows << " " << n << " " << a;
          for (int b = 0; b < n; ++b) {
            EXPECT_EQ(JtJ(a, b), four_lane_dot(p.J.col(std::max(a, b)).data(), p.J.col(std::min(a, b)).data(), rows))
                << rows << " rows, " << n << " parameters, (" << a << ", " << b << "), avx2 " << avx2;
          }
        }
        // And what Eigen's products give, to rounding.
        const Eigen::MatrixXd eigen = p.J.transpose() * p.J;
        EXPECT_LE((JtJ - eigen).norm(), 1e-14 * eigen.norm() * std::sqrt(static_cast<double>(rows)));
      }
    }
  }
}

TEST(NormalEquations, WeightedGramIsTheFourLaneDotOfTheWeightedColumn) {
  std::uint64_t seed = 100;
  for (Eigen::Index rows : {2, 5, 1024, 2051}) {
    for (int n : {3, 9, 10}) {
      const Problem p = random_problem(rows, n, seed++);
      for (bool avx2 : paths()) {
        Eigen::MatrixXd gram;
        weighted_gram(p.J, p.w, gram, avx2);
        for (int a = 0; a < n; ++a) {
          const Eigen::VectorXd weighted = p.w.cwiseProduct(p.J.col(a));
          for (int b = 0; b <= a; ++b) {
            const double expected = four_lane_dot(weighted.data(), p.J.col(b).data(), rows);
            EXPECT_EQ(gram(a, b), expected) << rows << " " << n << " (" << a << ", " << b << ")";
            EXPECT_EQ(gram(b, a), expected);
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace triax::detail
