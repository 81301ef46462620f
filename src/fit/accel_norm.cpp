#include "triax/fit/accel_norm.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "pose_jackknife.hpp"
#include "triax/fit/ellipsoid_li.hpp"
#include "triax/model/ellipsoid.hpp"
#include "triax/quality/residuals.hpp"
#include "upper_triangular_fit.hpp"

namespace triax {

double pose_spread(const std::vector<Eigen::Vector3d>& means, const Eigen::Vector3d& centre) {
  if (means.empty()) return 0.0;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& m : means) {
    const Eigen::Vector3d d = (m - centre).normalized();
    scatter += d * d.transpose();
  }
  scatter /= static_cast<double>(means.size());
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues().minCoeff();
}

Expected<Calibration> fit_accel_norm(const Eigen::Matrix3Xd& acc, const std::vector<StaticInterval>& intervals,
                                     const FitOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  const double g = options.reference > 0 ? options.reference : 1.0;
  if (intervals.size() < kMinNormPoses) {
    return Error{fmt::format("norm needs at least {} still poses spread over the sphere; found {} still interval{}",
                             kMinNormPoses, intervals.size(), intervals.size() == 1 ? "" : "s")};
  }
  const Eigen::Matrix3Xd samples = still_samples(acc, intervals);
  const std::vector<Eigen::Vector3d> means = interval_means(intervals, Sensor::accelerometer);

  // Start: the algebraic ellipsoid of the pose means, else a sphere about their midrange.
  FitOptions li_options = options;
  li_options.reference = g;
  Eigen::Matrix<double, 6, 1> upper;
  Eigen::Vector3d b;
  Eigen::Matrix3Xd mean_matrix(3, static_cast<Eigen::Index>(means.size()));
  for (std::size_t i = 0; i < means.size(); ++i) mean_matrix.col(static_cast<Eigen::Index>(i)) = means[i];
  if (auto start = fit_li(Sensor::accelerometer, mean_matrix, li_options)) {
    const Eigen::Matrix3d U = model::upper_cholesky(start->A.transpose() * start->A);
    upper << U(0, 0), U(0, 1), U(0, 2), U(1, 1), U(1, 2), U(2, 2);
    b = start->b;
  } else {
    b = (mean_matrix.rowwise().minCoeff() + mean_matrix.rowwise().maxCoeff()) / 2;
    const double radius = (mean_matrix.colwise() - b).colwise().norm().mean();
    upper << g / radius, 0, 0, g / radius, 0, g / radius;
  }
  const double spread = pose_spread(means, b);
  if (spread < 0.02) {
    return Error{
        fmt::format("the {} still poses do not span 3-D (spread {:.3f}; 0.333 is ideal): "
                    "turn the unit so that every axis points up and down at some pose",
                    means.size(), spread)};
  }

  ceres::Problem problem;
  for (Eigen::Index i = 0; i < samples.cols(); ++i) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<NormResidual, 1, 6, 3>(new NormResidual{samples.col(i), g}), nullptr,
        upper.data(), b.data());
  }
  const ceres::Solver::Options solver = detail::precise_solver_options(options.max_iterations, 1);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable() || !upper.allFinite() || !b.allFinite()) {
    return Error{"norm: the solver found no usable solution: " + summary.message};
  }

  Calibration cal = new_calibration(Sensor::accelerometer, "norm", options, g);
  cal.A = detail::upper_matrix(upper.data());
  cal.b = b;
  cal.samples = static_cast<std::size_t>(samples.cols());
  cal.intervals = intervals.size();
  cal.stats.iterations = static_cast<int>(summary.iterations.size());
  cal.stats.converged = summary.termination_type == ceres::CONVERGENCE;
  cal.stats.norm_rms_before = norm_rms(samples, g);
  cal.stats.norm_rms_after = norm_rms(samples, cal);
  if (!cal.stats.converged) {
    cal.warnings.push_back("norm: the solver stopped before converging: " + summary.message);
  }
  if (spread < 0.1) {
    cal.warnings.push_back(
        fmt::format("the poses are poorly spread over the sphere (spread {:.3f}; 0.333 is ideal)", spread));
  }
  // Standard errors: the jackknife over the poses, floored at the covariance at the optimum
  // scaled by the residual variance.
  const double dof = static_cast<double>(samples.cols()) - 9.0;
  if (dof > 0) {
    std::vector<int> pose;
    for (std::size_t k = 0; k < intervals.size(); ++k)
      pose.insert(pose.end(), intervals[k].size(), static_cast<int>(k));
    detail::set_pose_jackknife_errors(samples, pose, static_cast<int>(intervals.size()), upper.data(), b.data(), g,
                                      nullptr, 2.0 * summary.final_cost / dof, cal);
  }
  return cal;
}

}  // namespace triax
