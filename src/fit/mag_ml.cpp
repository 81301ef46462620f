#include "triax/fit/mag_ml.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "../core/has_avx2.hpp"
#include "dense_lm.hpp"
#include "geometric_rows.hpp"
#include "option_checks.hpp"
#include "robust_sigma.hpp"
#include "sandwich_covariance.hpp"
#include "triax/core/two_halves.hpp"
#include "triax/model/ellipsoid.hpp"
#include "triax/quality/residuals.hpp"
#include "upper_triangular_fit.hpp"

namespace triax {

int matrix_parameters(MagModel model) {
  switch (model) {
    case MagModel::hard:
      return 1;
    case MagModel::diagonal:
      return 3;
    case MagModel::full:
      return 6;
    case MagModel::planar:
      return 0;
  }
  return 0;
}

namespace {

// The six upper-triangular entries from the model's parameters.
template <class T>
void expand(MagModel model, const T* p, T* upper) {
  if (model == MagModel::full) {
    for (int k = 0; k < 6; ++k) upper[k] = p[k];
    return;
  }
  const bool hard = model == MagModel::hard;
  upper[0] = p[0];
  upper[3] = hard ? p[0] : p[1];
  upper[5] = hard ? p[0] : p[2];
  upper[1] = upper[2] = upper[4] = T(0);
}

// Samples [first, end)'s residuals into r and, when J is not null, their gradients as J's rows.
void geometric_rows(const Samples& h, double H, MagModel model, const Eigen::VectorXd& q, Eigen::Index first,
                    Eigen::Index end, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
  const int m = matrix_parameters(model);
  double upper[6];
  expand(model, q.data(), upper);
  const Eigen::Vector3d b = q.segment<3>(m);
  Eigen::Matrix3d U;
  U << upper[0], upper[1], upper[2], 0, upper[3], upper[4], 0, 0, upper[5];
  Eigen::Index i = first;
#if defined(__SSE2__)
  if (J) {
    // Four samples at once where the processor has AVX2, else two (the same bits).
    if (detail::has_avx2()) {
      for (; i + 3 < end; i += 4)
        detail::rows_of_four_samples(h.data() + i * h.outerStride(), h.outerStride(), H, model, U, b, m, r.data(), *J,
                                     i);
    }
    for (; i + 1 < end; i += 2)
      detail::rows_of_two_samples(h.data() + i * h.outerStride(), h.data() + (i + 1) * h.outerStride(), H, model, U, b,
                                  m, r.data(), *J, i);
  }
#endif
  for (; i < end; ++i) detail::row_of_sample(h.col(i), H, model, U, b, m, r[i], J, i);
}

// Every sample's: each row alone, so both cores for the 10^4 samples of a fit give the same
// bits as one.
void geometric_rows(const Samples& h, double H, MagModel model, const Eigen::VectorXd& q, Eigen::VectorXd& r,
                    Eigen::MatrixXd* J) {
  in_two_halves(h.cols(), Eigen::Index{4096},
                [&](Eigen::Index first, Eigen::Index end) { geometric_rows(h, H, model, q, first, end, r, J); });
}

std::vector<double> residuals(const Samples& x, const Eigen::Matrix3d& A, const Eigen::Vector3d& b, double H) {
  std::vector<double> r(static_cast<std::size_t>(x.cols()));
  const double upper[6] = {A(0, 0), A(0, 1), A(0, 2), A(1, 1), A(1, 2), A(2, 2)};
  const double centre[3] = {b[0], b[1], b[2]};
  for (Eigen::Index i = 0; i < x.cols(); ++i)
    GeometricResidual{x.col(i), H}(upper, centre, &r[static_cast<std::size_t>(i)]);
  return r;
}

std::string parameter_name(MagModel model, int k) {
  const int m = matrix_parameters(model);
  if (k >= m) return fmt::format("b_{}", "xyz"[k - m]);
  if (model == MagModel::hard) return "the scale";
  if (model == MagModel::diagonal) return fmt::format("A({0},{0})", k);
  static const char* full[6] = {"A(0,0)", "A(0,1)", "A(0,2)", "A(1,1)", "A(1,2)", "A(2,2)"};
  return full[k];
}

}  // namespace

Status MlOptions::validate() const {
  if (model == MagModel::planar) return Error{"model planar: the ellipse of one turn is fit_planar's, not ml's"};
  if (auto s = detail::check_loss_scale(loss_scale, "3x the start's robust residual spread"); !s) return s;
  if (auto s = detail::check_iterations(max_iterations); !s) return s;
  if (!(tolerance > 0 && tolerance < 1)) {
    return Error{fmt::format("solver tolerance {}: expected a relative change in (0, 1)", tolerance)};
  }
  return Ok{};
}

Expected<MlFit> fit_ml(const Samples& x, const Calibration& start, const MlOptions& options,
                       std::span<const int> block) {
  if (auto valid = options.validate(); !valid) return valid.error();
  if (!block.empty() && block.size() != static_cast<std::size_t>(x.cols())) {
    return Error{fmt::format("ml: {} block labels for {} samples", block.size(), x.cols())};
  }
  const double H = start.reference;
  if (!(H > 0)) return Error{"ml: the start has no field strength"};
  const int m = matrix_parameters(options.model);
  const int np = m + 3;
  if (x.cols() < 2 * np) return Error{fmt::format("ml: only {} samples, need at least {}", x.cols(), 2 * np)};
  // The start's metric as an upper-triangular matrix (same ellipsoid, frame fixed),
  // then reduced to the model.
  const Eigen::Matrix3d U = model::upper_cholesky(start.A.transpose() * start.A);
  double p[6] = {U(0, 0), U(0, 1), U(0, 2), U(1, 1), U(1, 2), U(2, 2)};
  if (options.model == MagModel::hard) p[0] = std::cbrt(U.determinant());
  if (options.model == MagModel::diagonal) p[0] = U(0, 0), p[1] = U(1, 1), p[2] = U(2, 2);
  double b[3] = {start.b[0], start.b[1], start.b[2]};

  MlFit fit;
  fit.model = options.model;
  if (options.loss != RobustLoss::none) {
    fit.loss_scale = options.loss_scale;
    // 3 robust sigmas of the start's raw residual.
    if (!(fit.loss_scale > 0)) fit.loss_scale = 3.0 * detail::robust_sigma(residuals(x, U, start.b, H));
    if (!(fit.loss_scale > 0)) fit.loss_scale = 1e-9 * (x.colwise() - start.b).colwise().norm().mean();
  }
  const detail::LossRho loss(options.loss, fit.loss_scale);
  Eigen::VectorXd parameters(np);
  for (int k = 0; k < m; ++k) parameters[k] = p[k];
  for (int k = 0; k < 3; ++k) parameters[m + k] = b[k];
  const auto evaluate = [&](const Eigen::VectorXd& q, Eigen::Index first, Eigen::Index end, Eigen::VectorXd& r,
                            Eigen::MatrixXd& J) { geometric_rows(x, H, options.model, q, first, end, r, &J); };
  detail::DenseLmOptions solver;
  solver.max_iterations = options.max_iterations;
  solver.function_tolerance = options.tolerance;
  solver.parameter_tolerance = options.tolerance;
  const detail::DenseLmSummary summary = detail::solve_dense_lm(evaluate, x.cols(), parameters, loss, solver);
  if (!summary.usable) return Error{"ml: the solver found no usable solution: " + summary.message};
  for (int k = 0; k < m; ++k) p[k] = parameters[k];
  for (int k = 0; k < 3; ++k) b[k] = parameters[m + k];

  double upper[6];
  expand(options.model, p, upper);
  Calibration& cal = fit.calibration;
  cal = start;
  cal.method = start.method + "+ml";
  cal.A = detail::upper_matrix(upper);
  cal.b = Eigen::Vector3d(b[0], b[1], b[2]);
  cal.A_std.reset();
  cal.b_std.reset();
  cal.stats.iterations = summary.iterations;
  cal.stats.converged = summary.converged;
  cal.stats.norm_rms_after = norm_rms(x, cal);
  cal.options["loss"] = std::string(to_string(options.loss));
  cal.options["model"] = std::string(to_string(options.model));
  if (!cal.stats.converged) cal.warnings.push_back("ml: the solver stopped before converging: " + summary.message);
  fit.cost = summary.cost;

  // The sandwich covariance from each residual's value and gradient at the optimum.
  const int blocks = block.empty() ? 0 : *std::max_element(block.begin(), block.end()) + 1;
  detail::SandwichCovariance sandwich(np, loss.ceres(), blocks);
  Eigen::VectorXd r(x.cols());
  Eigen::MatrixXd J(x.cols(), np);
  geometric_rows(x, H, options.model, parameters, r, &J);
  sandwich.add_rows(r, J, block);
  std::vector<double> res(r.data(), r.data() + r.size());
  if (!loss.none()) fit.downweighted = static_cast<std::size_t>((r.array().abs() > fit.loss_scale).count());
  fit.sigma = detail::robust_sigma(res);

  // Determined: the information, scaled to unit diagonal, must be well conditioned.
  if (const auto worst = sandwich.undetermined()) {
    fit.determined = false;
    fit.undetermined = fmt::format("the samples do not determine {} of the {} model",
                                   parameter_name(options.model, *worst), to_string(options.model));
    return fit;
  }
  const Eigen::MatrixXd C = sandwich.covariance();
  Eigen::MatrixXd honest = C;
  if (const auto jackknife = sandwich.block_jackknife()) {
    honest = detail::floor_covariance(C, *jackknife);
    fit.jackknife_blocks = blocks;
  }

  // Map to (A row by row, b), with the row flips of upper_matrix.
  Eigen::Matrix<double, 12, Eigen::Dynamic> T = Eigen::Matrix<double, 12, Eigen::Dynamic>::Zero(12, np);
  const int entry[6] = {0, 1, 2, 4, 5, 8};  // row-major index of each upper entry
  for (int k = 0; k < 6; ++k) {
    double one[6] = {0, 0, 0, 0, 0, 0}, out[6];
    for (int j = 0; j < m; ++j) {
      std::fill(one, one + 6, 0.0);
      one[j] = 1;
      expand(options.model, one, out);
      T(entry[k], j) = out[k];
    }
  }
  for (int j = 0; j < 3; ++j) T(9 + j, m + j) = 1;
  for (int row = 0; row < 3; ++row) {
    if (upper[row == 0 ? 0 : row == 1 ? 3 : 5] < 0) T.middleRows(3 * row, 3) *= -1;
  }
  fit.covariance_white = T * C * T.transpose();
  fit.covariance = T * honest * T.transpose();
  Eigen::Matrix3d A_std;
  for (int k = 0; k < 9; ++k) A_std(k / 3, k % 3) = std::sqrt(std::max(0.0, fit.covariance(k, k)));
  cal.A_std = A_std;
  cal.b_std = fit.covariance.diagonal().tail<3>().cwiseMax(0.0).cwiseSqrt();

  // Barely determined: a standard error above 2 % of the scale or of the radius (a
  // heading error of a degree from that parameter alone).
  const double scale = std::cbrt(std::abs(cal.A.determinant()));
  const double radius = H / scale;
  for (int k = 0; k < np; ++k) {
    const double se = std::sqrt(std::max(0.0, C(k, k)));
    const double relative = k < m ? se / scale : se / radius;
    if (relative > 0.02) {
      fit.determined = false;
      fit.undetermined = fmt::format("the samples barely determine {} of the {} model (standard error {:.1f} % of {})",
                                     parameter_name(options.model, k), to_string(options.model), 100 * relative,
                                     k < m ? "the scale" : "the field's radius");
      break;
    }
  }
  return fit;
}

Expected<Calibration> refine_ml(const Samples& x, const Calibration& start, const MlOptions& options) {
  auto fit = fit_ml(x, start, options);
  if (!fit) return fit.error();
  if (!fit->determined) return Error{"ml: " + fit->undetermined};
  return std::move(fit->calibration);
}

}  // namespace triax
