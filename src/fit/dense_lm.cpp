#include "dense_lm.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "normal_equations.hpp"
#include "triax/core/two_halves.hpp"
#include "triax/core/unset_allocator.hpp"

namespace triax::detail {
namespace {

// rho(r_i^2) and its two derivatives for each residual, computed once: the cost sums the
// first, and the correction of the rows (when the step is taken) uses the other two.
class LossValues {
 public:
  explicit LossValues(const ceres::LossFunction* loss) : loss_(loss) {}

  // 1/2 sum rho(r_i^2): the values in pieces on both cores, summed in order on this one
  // (the same bits as one loop).
  double cost_of(const Eigen::VectorXd& r) {
    if (!loss_) return 0.5 * r.squaredNorm();
    rho_.resize(3 * static_cast<std::size_t>(r.size()));
    in_two_halves(r.size(), Eigen::Index{4096}, [&](Eigen::Index first, Eigen::Index end) {
      for (Eigen::Index i = first; i < end; ++i) loss_->Evaluate(r[i] * r[i], rho_.data() + 3 * i);
    });
    double sum = 0;
    for (Eigen::Index i = 0; i < r.size(); ++i) sum += rho_[3 * static_cast<std::size_t>(i)];
    return 0.5 * sum;
  }

  // Every residual and row as the Gauss-Newton model of the robust cost sees them, each
  // alone (both cores, the same bits as on one); `r` is the one cost_of saw last.
  void correct(Eigen::VectorXd& r, Eigen::MatrixXd& J) const {
    if (!loss_) return;
    in_two_halves(r.size(), Eigen::Index{4096}, [&](Eigen::Index first, Eigen::Index end) {
      for (Eigen::Index i = first; i < end; ++i) correct_row(r[i], J, i, rho_.data() + 3 * i);
    });
  }

 private:
  static void correct_row(double& r, Eigen::MatrixXd& J, Eigen::Index i, const double* rho) {
    const double s = r * r;
    double alpha = 0;
    if (s > 0 && rho[2] > 0) alpha = 1 - std::sqrt(1 + 2 * s * rho[2] / rho[1]);
    // Where the loss is the square (Huber's inliers) nothing changes. (Where rho' rounds to a
    // root of 1 below, the scalings are exactly 1: the same bits.)
    if (rho[1] == 1 && alpha == 0) return;
    const double sqrt_rho1 = std::sqrt(rho[1]);
    r *= sqrt_rho1 / (1 - alpha);
    J.row(i) *= sqrt_rho1 * (1 - alpha);
  }

  const ceres::LossFunction* loss_;
  UnsetVector<double> rho_;  // rho, rho', rho'' of each residual of the last cost_of
};

}  // namespace

DenseLmSummary solve_dense_lm(const DenseResiduals& evaluate, Eigen::Index residuals, Eigen::VectorXd& x,
                              const ceres::LossFunction* loss, const DenseLmOptions& options) {
  const Eigen::Index n = x.size();
  DenseLmSummary summary;
  Eigen::VectorXd r(residuals), trial_r(residuals);
  Eigen::MatrixXd J(residuals, n), trial_J(residuals, n);
  evaluate(x, r, &J);
  LossValues losses(loss);
  summary.cost = losses.cost_of(r);
  if (!std::isfinite(summary.cost)) {
    summary.usable = false;
    summary.message = "the start's cost is not finite";
    return summary;
  }
  losses.correct(r, J);
  double radius = 1e4, decrease = 2;
  Eigen::MatrixXd JtJ;
  Eigen::VectorXd gradient;
  while (true) {
    normal_equations(J, r, JtJ, gradient);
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
      trial_cost = losses.cost_of(trial_r);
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
      losses.correct(r, J);  // r is trial_r, the residuals cost_of saw last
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
