// What the Ceres fits over an upper-triangular A and an offset b share: the solver
// settings and reading A back (their standard errors: pose_jackknife.hpp). Internal header.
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

}  // namespace triax::detail
