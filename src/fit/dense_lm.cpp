#include "dense_lm.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "normal_equations.hpp"
#include "triax/core/two_halves.hpp"
#include "triax/core/unset_allocator.hpp"

namespace triax::detail {
namespace {

// The residuals and rows at x as the Gauss-Newton model of the robust cost sees them, and
// the cost 1/2 sum rho(r_i^2). Each stretch of rows is computed, its losses evaluated and
// its rows corrected while it is in cache (three passes over the 1.4 MB of J were most of
// an iteration), on both cores; the cost is summed in order on this one, so the bits are
// those of one loop.
class CorrectedRows {
 public:
  CorrectedRows(const DenseResiduals& evaluate, const LossRho& loss, Eigen::Index rows)
      : evaluate_(evaluate), loss_(loss), rho0_(static_cast<std::size_t>(rows)) {}

  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& J) {
    constexpr Eigen::Index kStretch = LossRho::kMaxStretch;  // rows: 18 KB of a 9-column J
    in_two_halves(r.size(), Eigen::Index{4096}, [&](Eigen::Index first, Eigen::Index end) {
      for (Eigen::Index begin = first; begin < end; begin += kStretch) {
        const Eigen::Index stop = std::min(end, begin + kStretch);
        evaluate_(x, begin, stop, r, J);
        if (loss_.none()) continue;
        if (loss_.huber()) {
          // Huber's rho'' is never positive: each residual and row scaled by sqrt(rho'), the
          // inliers' by 1 (x 1 is x: the bits of correct_row, which leaves them).
          double root_rho1[kStretch];
          const Eigen::Index m = stop - begin;
          loss_.huber_values(r.data() + begin, m, rho0_.data() + begin, root_rho1);
          const Eigen::Map<const Eigen::ArrayXd> factor(root_rho1, m);
          r.segment(begin, m).array() *= factor;
          for (Eigen::Index k = 0; k < J.cols(); ++k) J.col(k).segment(begin, m).array() *= factor;
          continue;
        }
        for (Eigen::Index i = begin; i < stop; ++i) {
          double rho[3];
          loss_(r[i] * r[i], rho);
          rho0_[static_cast<std::size_t>(i)] = rho[0];
          correct_row(r[i], J, i, rho);
        }
      }
    });
    if (loss_.none()) return 0.5 * r.squaredNorm();
    double sum = 0;
    for (const double rho0 : rho0_) sum += rho0;
    return 0.5 * sum;
  }

 private:
  // Triggs' correction of the row and residual whose loss values are rho.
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

  const DenseResiduals& evaluate_;
  const LossRho& loss_;
  UnsetVector<double> rho0_;  // rho of each residual
};

}  // namespace

DenseLmSummary solve_dense_lm(const DenseResiduals& evaluate, Eigen::Index residuals, Eigen::VectorXd& x,
                              const LossRho& loss, const DenseLmOptions& options) {
  const Eigen::Index n = x.size();
  DenseLmSummary summary;
  Eigen::VectorXd r(residuals), trial_r(residuals);
  Eigen::MatrixXd J(residuals, n), trial_J(residuals, n);
  CorrectedRows rows(evaluate, loss, residuals);
  summary.cost = rows(x, r, J);
  if (!std::isfinite(summary.cost)) {
    summary.usable = false;
    summary.message = "the start's cost is not finite";
    return summary;
  }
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
      trial_cost = rows(trial, trial_r, trial_J);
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
