#include "triax/fit/ellipsoid_li.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "triax/quality/residuals.hpp"

namespace triax {

Status check_ellipsoid_samples(const QuadricScatter& scatter) {
  if (scatter.count() < 10) {
    return Error{
        fmt::format("only {} samples; an ellipsoid has 9 parameters and needs at least 10 samples, "
                    "better thousands over all orientations",
                    scatter.count())};
  }
  // Fourth powers of the samples are summed: beyond ~1e75 they overflow.
  const Eigen::Matrix3d cov = scatter.covariance();
  if (!cov.allFinite() || !scatter.mean().allFinite() || cov.cwiseAbs().maxCoeff() > 1e140) {
    return Error{"the values are too large to fit (their fourth powers overflow): scale the data down first"};
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d spread = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  const double scale = std::max(scatter.mean().norm(), spread.maxCoeff());
  if (!(spread.maxCoeff() > 1e-9 * std::max(scale, 1e-300))) {
    return Error{"the samples do not change: the sensor was not turned (no motion)"};
  }
  // A turn about one axis only (yaw on a table) puts the samples on a circle.
  if (spread.minCoeff() < 0.05 * spread.maxCoeff()) {
    return Error{
        fmt::format("the samples lie close to a plane (spread {:.3g} across it against {:.3g} along it): "
                    "the sensor was turned about one axis only; turn it through all orientations",
                    spread.minCoeff(), spread.maxCoeff())};
  }
  return Ok{};
}

Expected<model::Ellipsoid> fit_li_ellipsoid(const QuadricScatter& scatter, bool center) {
  const Eigen::Vector3d origin = center ? scatter.mean() : Eigen::Vector3d::Zero();
  const double scale = scatter.rms_radius(origin);
  if (!(scale > 0)) return Error{"the samples are all at the origin"};
  const Matrix10d S = scatter.scatter(origin, scale);
  using Matrix6d = Eigen::Matrix<double, 6, 6>;
  const Matrix6d S11 = S.topLeftCorner<6, 6>();
  const Eigen::Matrix<double, 6, 4> S12 = S.topRightCorner<6, 4>();
  const Eigen::Matrix4d S22 = S.bottomRightCorner<4, 4>();
  const Eigen::FullPivLU<Eigen::Matrix4d> S22_lu(S22);
  if (!S22_lu.isInvertible()) return Error{"the samples do not span 3-D (singular linear block)"};
  const Eigen::Matrix<double, 4, 6> S22inv_S21 = S22_lu.solve(S12.transpose());
  const Matrix6d reduced = S11 - S12 * S22inv_S21;

  Matrix6d C1 = Matrix6d::Zero();
  C1.topLeftCorner<3, 3>() << -1, 1, 1, 1, -1, 1, 1, 1, -1;
  C1(3, 3) = C1(4, 4) = C1(5, 5) = -4;
  const Matrix6d C1inv = C1.inverse();
  const Eigen::EigenSolver<Matrix6d> eig(C1inv * reduced);
  if (eig.info() != Eigen::Success) return Error{"the ellipsoid eigen-problem did not converge"};

  double best = std::numeric_limits<double>::infinity();
  Eigen::Matrix<double, 6, 1> v1;
  bool found = false;
  for (int i = 0; i < 6; ++i) {
    const auto lambda = eig.eigenvalues()[i];
    if (std::abs(lambda.imag()) > 1e-9 * std::max(1.0, std::abs(lambda.real()))) continue;
    Eigen::Matrix<double, 6, 1> v = eig.eigenvectors().col(i).real();
    const double constraint = v.dot(C1 * v);
    if (!(constraint > 0)) continue;
    const double residual = v.dot(reduced * v) / constraint;
    if (residual < best) {
      best = residual;
      v1 = v / std::sqrt(constraint);
      found = true;
    }
  }
  if (!found) {
    return Error{
        "no ellipsoid fits the samples (no eigenvector meets 4J - I^2 > 0): "
        "the data is not an ellipsoid or covers too few orientations"};
  }
  const Eigen::Vector4d v2 = -S22inv_S21 * v1;
  Eigen::Matrix3d M;
  M << v1[0], v1[5], v1[4], v1[5], v1[1], v1[3], v1[4], v1[3], v1[2];
  const Eigen::Vector3d n(v2[0], v2[1], v2[2]);
  auto unit = model::ellipsoid_from_quadric(M, n, v2[3]);
  if (!unit) return unit.error();
  // Back from u = (x - origin) / scale.
  model::Ellipsoid e = *unit;
  e.centre = origin + scale * unit->centre;
  e.M = unit->M / (scale * scale);
  return e;
}

Expected<Calibration> li_calibration(Sensor sensor, const QuadricScatter& scatter, const FitOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  if (auto s = check_ellipsoid_samples(scatter); !s) return s.error();
  auto e = fit_li_ellipsoid(scatter, options.center);
  if (!e) return e.error();
  Calibration cal =
      new_calibration(sensor, "li", options, options.reference > 0 ? options.reference : e->mean_radius());
  cal.b = e->centre;
  cal.A = cal.reference * model::sqrt_spd(e->unit_metric());
  cal.samples = scatter.count();
  return cal;
}

Expected<Calibration> fit_li(Sensor sensor, const Samples& x, const FitOptions& options) {
  QuadricScatter scatter;
  scatter.add(x);
  auto cal = li_calibration(sensor, scatter, options);
  if (!cal) return cal;
  cal->stats.norm_rms_before = norm_rms(x, cal->reference);
  cal->stats.norm_rms_after = norm_rms(x, *cal);
  return cal;
}

}  // namespace triax
