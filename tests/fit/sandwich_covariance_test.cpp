#include "fit/sandwich_covariance.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "triax/sim/random.hpp"

namespace triax::detail {
namespace {

// add_rows (matrix products, the rows of each block gathered) sums what add sums row by
// row, under each loss, with labels outside the blocks ignored alike.
TEST(SandwichCovariance, RowsAtOnceEqualRowByRow) {
  const int np = 9, blocks = 5;
  const Eigen::Index n = 3000;
  sim::Random rng(4);
  Eigen::VectorXd r(n);
  Eigen::MatrixXd J(n, np);
  std::vector<int> block(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    r[i] = rng.normal() * (i % 50 == 0 ? 20 : 1);  // a few beyond the losses' scale
    for (int k = 0; k < np; ++k) J(i, k) = rng.normal();
    block[static_cast<std::size_t>(i)] = static_cast<int>(i % 7) - 1;  // -1 and 5: no block
  }
  const std::unique_ptr<ceres::LossFunction> huber = std::make_unique<ceres::HuberLoss>(2.0);
  const std::unique_ptr<ceres::LossFunction> cauchy = std::make_unique<ceres::CauchyLoss>(2.0);
  const std::vector<const ceres::LossFunction*> losses = {nullptr, huber.get(), cauchy.get()};
  for (const ceres::LossFunction* loss : losses) {
    SandwichCovariance one(np, loss, blocks), all(np, loss, blocks);
    for (Eigen::Index i = 0; i < n; ++i) one.add(r[i], J.row(i).transpose(), block[static_cast<std::size_t>(i)]);
    all.add_rows(r, J, block);
    const Eigen::MatrixXd C1 = one.covariance(), C2 = all.covariance();
    EXPECT_LE((C1 - C2).norm(), 1e-12 * C1.norm());
    const auto J1 = one.block_jackknife(), J2 = all.block_jackknife();
    ASSERT_TRUE(J1 && J2);
    EXPECT_LE((*J1 - *J2).norm(), 1e-12 * J1->norm());
    const auto W1 = one.scaled_inverse_information(1.0), W2 = all.scaled_inverse_information(1.0);
    ASSERT_TRUE(W1 && W2);
    EXPECT_LE((*W1 - *W2).norm(), 1e-12 * W1->norm());
  }
}

}  // namespace
}  // namespace triax::detail
