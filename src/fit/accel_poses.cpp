#include "triax/fit/accel_poses.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "option_checks.hpp"
#include "pose_jackknife.hpp"
#include "robust_sigma.hpp"
#include "triax/fit/accel_norm.hpp"
#include "triax/fit/ellipsoid_li.hpp"
#include "triax/model/ellipsoid.hpp"
#include "upper_triangular_fit.hpp"

namespace triax {

Status PoseFitOptions::validate() const {
  if (auto s = detail::check_gravity(gravity); !s) return s;
  if (auto s = detail::check_loss_scale(loss_scale, "3 robust sigmas of the start"); !s) return s;
  return detail::check_iterations(max_iterations);
}

Expected<Calibration> fit_accel_poses(const std::vector<Eigen::Vector3d>& means, const PoseFitOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  if (means.size() < 10) {
    return Error{
        fmt::format("{} still poses; the accelerometer's 9 parameters need at least 10 (better 12 or more "
                    "spread over the sphere)",
                    means.size())};
  }
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(means.size()));
  for (std::size_t k = 0; k < means.size(); ++k) m.col(static_cast<Eigen::Index>(k)) = means[k];
  FitOptions fo;
  fo.reference = options.gravity;
  fo.unit = options.unit;
  auto start = fit_li(Sensor::accelerometer, m, fo);
  if (!start) return start.error().prefixed("the still poses do not determine an ellipsoid: ");
  const Eigen::Matrix3d U = model::upper_cholesky(start->A.transpose() * start->A);
  double upper[6] = {U(0, 0), U(0, 1), U(0, 2), U(1, 1), U(1, 2), U(2, 2)};
  double b[3] = {start->b[0], start->b[1], start->b[2]};

  std::unique_ptr<ceres::LossFunction> loss;
  if (options.loss != RobustLoss::none) {
    double scale = options.loss_scale;
    if (!(scale > 0)) {
      std::vector<double> r;
      for (const auto& a : means) r.push_back(std::abs((start->A * (a - start->b)).norm() - options.gravity));
      scale = std::max(3 * detail::robust_sigma(r), 1e-12 * options.gravity);
    }
    if (options.loss == RobustLoss::huber) loss = std::make_unique<ceres::HuberLoss>(scale);
    if (options.loss == RobustLoss::cauchy) loss = std::make_unique<ceres::CauchyLoss>(scale);
  }
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  for (const auto& a : means) {
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<NormResidual, 1, 6, 3>(new NormResidual{a, options.gravity}), loss.get(), upper,
        b);
  }
  const ceres::Solver::Options solver = detail::precise_solver_options(options.max_iterations, 1);
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  if (!summary.IsSolutionUsable()) return Error{"accelerometer pose fit: no usable solution: " + summary.message};

  Calibration cal = new_calibration(Sensor::accelerometer, "poses", fo, options.gravity);
  cal.A = detail::upper_matrix(upper);
  cal.b = Eigen::Vector3d(b[0], b[1], b[2]);
  cal.samples = means.size();
  cal.intervals = means.size();
  cal.stats.iterations = static_cast<int>(summary.iterations.size());
  cal.stats.converged = summary.termination_type == ceres::CONVERGENCE;
  cal.options["loss"] = std::string(to_string(options.loss));
  double before = 0, after = 0;
  for (const auto& a : means) {
    before += std::pow(1 - a.norm() / options.gravity, 2);
    after += std::pow(1 - cal.apply(a).norm() / options.gravity, 2);
  }
  cal.stats.norm_rms_before = std::sqrt(before / static_cast<double>(means.size()));
  cal.stats.norm_rms_after = std::sqrt(after / static_cast<double>(means.size()));
  const double dof = static_cast<double>(means.size()) - 9;
  const double sigma2 = after * options.gravity * options.gravity / dof;
  std::vector<int> pose(means.size());
  for (std::size_t k = 0; k < pose.size(); ++k) pose[k] = static_cast<int>(k);
  detail::set_pose_jackknife_errors(m, pose, static_cast<int>(means.size()), upper, b, options.gravity, loss.get(),
                                    sigma2, cal);
  return cal;
}

}  // namespace triax
