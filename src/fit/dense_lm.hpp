// Levenberg-Marquardt for few parameters and many scalar residuals, each under the same
// robust loss: what the magnetometer's geometric fit is (9 parameters, 10^4 residuals).
// Ceres solves it too, but through one residual block per sample, whose bookkeeping costs
// several times the residual itself; here a residual is a row of one dense Jacobian.
//
// The same problem and the same algorithm as Ceres' trust-region LM with Jacobi scaling
// and DENSE_QR, so the same optimum: cost = 1/2 sum rho(r_i^2); the Gauss-Newton model
// from residuals and rows corrected for the loss (Triggs et al.: r~ = sqrt(rho') r /
// (1 - alpha), J~ = sqrt(rho') (1 - alpha) J, alpha = 1 - sqrt(1 + 2 s rho'' / rho'),
// alpha = 0 where rho'' <= 0, as for Huber and Cauchy); the step solves
//   (J~^T J~ + D / radius) dx = -J~^T r~,   D = diag(J~^T J~) clamped to [1e-6, 1e32]
// in columns scaled by 1 / (1 + |column|); the radius grows by 1 / max(1/3, 1 - (2 q - 1)^3)
// after a step whose actual over predicted decrease q exceeds 1e-3, and halves (then
// quarters, ...) after one that does not. It stops when an accepted step changes the cost
// by under function_tolerance of it, when the step is under parameter_tolerance of |x|, or
// when the gradient's largest entry is under gradient_tolerance. Internal header.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

#include "loss_rho.hpp"

namespace triax::detail {

struct DenseLmOptions {
  int max_iterations = 100;
  double function_tolerance = 1e-12;
  double parameter_tolerance = 1e-12;
  double gradient_tolerance = 1e-16;
};

// Writes residuals [first, end) into r and their gradients as J's rows (r and J already
// sized for every residual); called for stretches of a few hundred at once, from two
// threads at a time for stretches apart.
using DenseResiduals = std::function<void(const Eigen::VectorXd& x, Eigen::Index first, Eigen::Index end,
                                          Eigen::VectorXd& r, Eigen::MatrixXd& J)>;

struct DenseLmSummary {
  int iterations = 0;      // steps tried, accepted or not (Ceres counts the same, plus its zeroth)
  bool converged = false;  // a tolerance was met (not: out of iterations)
  bool usable = true;      // the start's cost was finite
  double cost = 0.0;       // 1/2 sum rho(r^2) at the solution
  std::string message;     // why it stopped
};

// Minimises from x (changed in place) over `residuals` residuals.
DenseLmSummary solve_dense_lm(const DenseResiduals& evaluate, Eigen::Index residuals, Eigen::VectorXd& x,
                              const LossRho& loss, const DenseLmOptions& options);

}  // namespace triax::detail
