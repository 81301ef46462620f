#include "dense_lm.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "triax/core/two_halves.hpp"

namespace triax::detail {
namespace {

// 1/2 sum rho(r_i^2).
double cost_of(const Eigen::VectorXd& r, const ceres::LossFunction* loss) {
  if (!loss) return 0.5 * r.squaredNorm();
  double sum = 0;
  for (Eigen::Index i = 0; i < r.size(); ++i) {
    double rho[3];
    loss->Evaluate(r[i] * r[i], rho);
    sum += rho[0];
  }
  return 0.5 * sum;
}

// One residual and its row (J's row i) as the Gauss-Newton model of the robust cost sees them.
void correct_row(double& r, Eigen::MatrixXd& J, Eigen::Index i, const ceres::LossFunction* loss) {
  const double s = r * r;
  double rho[3];
  loss->Evaluate(s, rho);
  const double sqrt_rho1 = std::sqrt(rho[1]);
  double alpha = 0;
  if (s > 0 && rho[2] > 0) alpha = 1 - std::sqrt(1 + 2 * s * rho[2] / rho[1]);
  if (sqrt_rho1 == 1 && alpha == 0) return;  // where the loss is the square (Huber's inliers)
  r *= sqrt_rho1 / (1 - alpha);
  J.row(i) *= sqrt_rho1 * (1 - alpha);
}

// Every residual and row, each alone (both cores, the same bits as on one).
void correct_for_loss(Eigen::VectorXd& r, Eigen::MatrixXd& J, const ceres::LossFunction* loss) {
  if (!loss) return;
  in_two_halves(r.size(), Eigen::Index{4096}, [&](Eigen::Index first, Eigen::Index end) {
    for (Eigen::Index i = first; i < end; ++i) correct_row(r[i], J, i, loss);
  });
}

}  // namespace

DenseLmSummary solve_dense_lm(const DenseResiduals& evaluate, Eigen::Index residuals, Eigen::VectorXd& x,
                              const ceres::LossFunction* loss, const DenseLmOptions& options) {
  const Eigen::Index n = x.size();
  DenseLmSummary summary;
  Eigen::VectorXd r(residuals), trial_r(residuals);
  Eigen::MatrixXd J(residuals, n), trial_J(residuals, n);
  evaluate(x, r, &J);
  summary.cost = cost_of(r, loss);
  if (!std::isfinite(summary.cost)) {
    summary.usable = false;
    summary.message = "the start's cost is not finite";
    return summary;
  }
  correct_for_loss(r, J, loss);
  double radius = 1e4, decrease = 2;
  while (true) {
    const Eigen::VectorXd gradient = J.transpose() * r;
    if (gradient.cwiseAbs().maxCoeff() <= options.gradient_tolerance) {
      summary.converged = true;
      summary.message = "gradient tolerance reached";
      return summary;
    }
    if (summary.iterations >= options.max_iterations) {
      summary.message = "maximum number of iterations reached";
      return summary;
    }
    ++summary.iterations;
    // J^T J from its lower half (a symmetric rank update: half the products of J^T * J).
    Eigen::MatrixXd JtJ = Eigen::MatrixXd::Zero(n, n);
    JtJ.selfadjointView<Eigen::Lower>().rankUpdate(J.transpose());
    JtJ = JtJ.selfadjointView<Eigen::Lower>();
    const Eigen::VectorXd scale = (1.0 + JtJ.diagonal().array().sqrt()).inverse().matrix();
    const Eigen::MatrixXd information = scale.asDiagonal() * JtJ * scale.asDiagonal();
    const Eigen::VectorXd g = scale.cwiseProduct(gradient);
    Eigen::MatrixXd damped = information;
    damped.diagonal() += information.diagonal().cwiseMax(1e-6).cwiseMin(1e32) / radius;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(damped);
    const Eigen::VectorXd step_scaled = ldlt.solve(-g);
    const Eigen::VectorXd step = scale.cwiseProduct(step_scaled);
    const double predicted = -(g.dot(step_scaled) + 0.5 * step_scaled.dot(information * step_scaled));
    if (ldlt.info() == Eigen::Success && step.allFinite() &&
        step.norm() <= options.parameter_tolerance * (x.norm() + options.parameter_tolerance)) {
      summary.converged = true;
      summary.message = "parameter tolerance reached";
      return summary;
    }
    Eigen::VectorXd trial = x + step;
    double trial_cost = INFINITY;
    if (ldlt.info() == Eigen::Success && step.allFinite()) {
      // The rows too: most steps are taken, and then they are the next iteration's.
      evaluate(trial, trial_r, &trial_J);
      trial_cost = cost_of(trial_r, loss);
    }
    const double quality = (summary.cost - trial_cost) / predicted;
    if (std::isfinite(trial_cost) && predicted > 0 && quality > 1e-3) {
      const double change = summary.cost - trial_cost;
      x = std::move(trial);
      summary.cost = trial_cost;
      radius = std::min(1e16, radius / std::max(1.0 / 3.0, 1 - std::pow(2 * quality - 1, 3)));
      decrease = 2;
      r.swap(trial_r);
      J.swap(trial_J);
      correct_for_loss(r, J, loss);
      if (std::abs(change) <= options.function_tolerance * (summary.cost + change)) {
        summary.converged = true;
        summary.message = "function tolerance reached";
        return summary;
      }
    } else {
      radius /= decrease;
      decrease *= 2;
      if (radius < 1e-32) {
        summary.converged = true;
        summary.message = "the trust region shrank to nothing: no step lowers the cost";
        return summary;
      }
    }
  }
}

}  // namespace triax::detail
