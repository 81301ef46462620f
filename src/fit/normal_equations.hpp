// J^T J and J^T r for a tall, narrow J (a row per residual, a column per parameter: the
// magnetometer's 20,000 x 4..9), what each Levenberg-Marquardt iteration solves with, and
// J^T diag(w) J, what the sandwich covariance is made of.
// Eigen's products pack J into blocks for a general matrix product, twice an iteration,
// which costs more than the sums; here every entry is a dot product of two columns, taken
// 1024 rows at a time so that the columns stay in the cache.
//
// Each sum has four lanes: lane l adds the products of rows i = l (mod 4) in order (a
// multiply, then an add: never fused), the lanes then added as (l0 + l2) + (l1 + l3). That
// order is the same with SSE2 (two registers) and AVX2 (one), so the bits do not depend on
// the processor. Internal header.
#pragma once

#include <Eigen/Core>

namespace triax::detail {

// JtJ (n x n, both halves) and Jtr (n) of J (rows x n, column-major) and r (rows).
// `avx2`: the four lanes in one register (where the processor has it; the same bits).
void normal_equations(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, Eigen::MatrixXd& JtJ, Eigen::VectorXd& Jtr,
                      bool avx2);
void normal_equations(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, Eigen::MatrixXd& JtJ, Eigen::VectorXd& Jtr);

// gram = J^T diag(w) J (both halves): each sum adds (w_i J_ia) J_ib in the lanes' order.
void weighted_gram(const Eigen::MatrixXd& J, const Eigen::VectorXd& w, Eigen::MatrixXd& gram, bool avx2);
void weighted_gram(const Eigen::MatrixXd& J, const Eigen::VectorXd& w, Eigen::MatrixXd& gram);

}  // namespace triax::detail
