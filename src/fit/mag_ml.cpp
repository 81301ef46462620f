#include "triax/fit/mag_ml.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "triax/model/ellipsoid.hpp"
#include "triax/quality/residuals.hpp"
#include "upper_triangular_fit.hpp"

namespace triax {

std::string_view to_string(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::none:
      return "none";
    case RobustLoss::huber:
      return "huber";
    case RobustLoss::cauchy:
      return "cauchy";
  }
  return "?";
}

Expected<Calibration> refine_ml(const Samples& x, const Calibration& start, const MlOptions& options) {
  const double H = start.reference;
  if (!(H > 0)) return Error{"ml: the start has no field strength"};
  if (x.cols() < 10) return Error{fmt::format("ml: only {} samples, need at least 10", x.cols())};
  // Upper-triangular with the start's metric: same ellipsoid, frame fixed.
  const Eigen::Matrix3d U = model::upper_cholesky(start.A.transpose() * start.A);
  double upper[6] = {U(0, 0), U(0, 1), U(0, 2), U(1, 1), U(1, 2), U(2, 2)};
  double b[3] = {start.b[0], start.b[1], start.b[2]};

  double scale = options.loss_scale;
  if (options.loss != RobustLoss::none && !(scale > 0)) {
    // 1.4826 x the median absolute residual (raw units): sigma for Gaussian noise, blind to
    // outliers.
    std::vector<double> r(static_cast<std::size_t>(x.cols()));
    for (Eigen::Index i = 0; i < x.cols(); ++i)
      r[static_cast<std::size_t>(i)] = std::abs((start.A * (x.col(i) - start.b)).norm() - H);
    std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
    scale = 2.0 * 1.4826 * r[r.size() / 2];
    if (!(scale > 0)) scale = 1e-9 * H;
  }
  ceres::Problem problem;
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    ceres::LossFunction* loss = nullptr;  // owned by the problem
    if (options.loss == RobustLoss::huber) loss = new ceres::HuberLoss(scale);
    if (options.loss == RobustLoss::cauchy) loss = new ceres::CauchyLoss(scale);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<GeometricResidual, 1, 6, 3>(new GeometricResidual{x.col(i), H}), loss, upper,
        b);
  }
  const ceres::Solver::Options solver = detail::precise_solver_options(options.max_iterations, 2);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable()) return Error{"ml: the solver found no usable solution: " + summary.message};

  Calibration cal = start;
  cal.method = start.method + "+ml";
  cal.A = detail::upper_matrix(upper);
  cal.b = Eigen::Vector3d(b[0], b[1], b[2]);
  cal.stats.iterations = static_cast<int>(summary.iterations.size());
  cal.stats.converged = summary.termination_type == ceres::CONVERGENCE;
  cal.stats.norm_rms_after = norm_rms(x, cal);
  cal.options["loss"] = std::string(to_string(options.loss));
  if (!cal.stats.converged) cal.warnings.push_back("ml: the solver stopped before converging: " + summary.message);
  // Standard errors: the covariance at the optimum times the residual variance.
  const double dof = static_cast<double>(x.cols()) - 9.0;
  if (dof > 0) {
    double sum = 0;
    for (Eigen::Index i = 0; i < x.cols(); ++i) {
      const Eigen::Vector3d d = x.col(i) - cal.b;
      const double e = d.norm() * (1 - H / (cal.A * d).norm());
      sum += e * e;
    }
    detail::set_standard_errors(problem, upper, b, sum / dof, 2, cal);
  }
  return cal;
}

}  // namespace triax
