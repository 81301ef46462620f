// What the Ceres fits over an upper-triangular A and an offset b share: the solver
// settings, reading A back, and the standard errors from the covariance. Internal header.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "triax/core/calibration.hpp"

namespace triax::detail {

inline ceres::Solver::Options precise_solver_options(int max_iterations, int threads) {
  ceres::Solver::Options solver;
  solver.max_num_iterations = max_iterations;
  solver.linear_solver_type = ceres::DENSE_QR;
  solver.function_tolerance = 1e-14;
  solver.parameter_tolerance = 1e-14;
  solver.gradient_tolerance = 1e-16;
  solver.logging_type = ceres::SILENT;
  solver.num_threads = threads;
  return solver;
}

// The matrix of the six entries; rows with a negative diagonal flipped (same A^T A).
inline Eigen::Matrix3d upper_matrix(const double* upper) {
  Eigen::Matrix3d A;
  A << upper[0], upper[1], upper[2], 0, upper[3], upper[4], 0, 0, upper[5];
  for (int r = 0; r < 3; ++r) {
    if (A(r, r) < 0) A.row(r) *= -1;
  }
  return A;
}

// A_std and b_std from the covariance at the optimum scaled by the residual variance
// `sigma2`; left unset when the covariance cannot be computed.
inline void set_standard_errors(ceres::Problem& problem, const double* upper, const double* b, double sigma2,
                                int threads, Calibration& cal) {
  ceres::Covariance::Options options;
  options.num_threads = threads;
  ceres::Covariance covariance(options);
  const std::vector<std::pair<const double*, const double*>> blocks = {{upper, upper}, {b, b}};
  if (!covariance.Compute(blocks, &problem)) return;
  double cu[36], cb[9];
  covariance.GetCovarianceBlock(upper, upper, cu);
  covariance.GetCovarianceBlock(b, b, cb);
  Eigen::Matrix3d A_std = Eigen::Matrix3d::Zero();
  const int rows[6] = {0, 0, 0, 1, 1, 2}, cols[6] = {0, 1, 2, 1, 2, 2};
  for (int k = 0; k < 6; ++k) A_std(rows[k], cols[k]) = std::sqrt(std::max(0.0, sigma2 * cu[7 * k]));
  cal.A_std = A_std;
  cal.b_std = Eigen::Vector3d(std::sqrt(std::max(0.0, sigma2 * cb[0])), std::sqrt(std::max(0.0, sigma2 * cb[4])),
                              std::sqrt(std::max(0.0, sigma2 * cb[8])));
}

}  // namespace triax::detail
