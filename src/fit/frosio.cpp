#include "triax/fit/frosio.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "triax/model/ellipsoid.hpp"
#include "triax/quality/residuals.hpp"

namespace triax {
namespace {

using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;

// theta = (p11, p22, p33, p12, p13, p23, o_x, o_y, o_z)
Eigen::Matrix3d metric(const Vector9d& theta) {
  Eigen::Matrix3d P;
  P << theta[0], theta[3], theta[4], theta[3], theta[1], theta[5], theta[4], theta[5], theta[2];
  return P;
}

double cost(const Eigen::Matrix3Xd& u, const Vector9d& theta) {
  const Eigen::Matrix3d P = metric(theta);
  const Eigen::Vector3d o = theta.tail<3>();
  double f = 0;
  for (Eigen::Index i = 0; i < u.cols(); ++i) {
    const Eigen::Vector3d w = u.col(i) - o;
    const double r = w.dot(P * w) - 1.0;
    f += r * r;
  }
  return f;
}

}  // namespace

Expected<Calibration> fit_frosio(Sensor sensor, const Samples& x, const FitOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  if (!(options.reference > 0)) return Error{"frosio needs the reference magnitude (gravity or field)"};
  if (x.cols() < 10) return Error{fmt::format("frosio: only {} samples, need at least 10", x.cols())};
  const double g = options.reference;
  const Eigen::Vector3d origin = options.center ? Eigen::Vector3d(x.rowwise().mean()) : Eigen::Vector3d::Zero();
  const Eigen::Matrix3Xd u = (x.colwise() - origin) / g;

  Vector9d theta;
  theta << 1, 1, 1, 0, 0, 0, 0, 0, 0;
  const double initial_cost = cost(u, theta);
  double current = initial_cost;
  bool converged = false;
  int iteration = 0;
  for (; iteration < options.max_iterations; ++iteration) {
    const Eigen::Matrix3d P = metric(theta);
    const Eigen::Vector3d o = theta.tail<3>();
    Matrix9d JtJ = Matrix9d::Zero();
    Vector9d Jtr = Vector9d::Zero();
    for (Eigen::Index i = 0; i < u.cols(); ++i) {
      const Eigen::Vector3d w = u.col(i) - o;
      const double r = w.dot(P * w) - 1.0;
      Vector9d j;
      j << w.x() * w.x(), w.y() * w.y(), w.z() * w.z(), 2 * w.x() * w.y(), 2 * w.x() * w.z(), 2 * w.y() * w.z(),
          -2 * (P * w);
      JtJ.selfadjointView<Eigen::Lower>().rankUpdate(j);
      Jtr += j * r;
    }
    JtJ = JtJ.selfadjointView<Eigen::Lower>();
    const Vector9d step = -JtJ.ldlt().solve(Jtr);
    if (!step.allFinite()) break;
    theta += step;
    const double next = cost(u, theta);
    if (!std::isfinite(next) || next > 1e12 * (initial_cost + 1.0)) break;
    const bool small_step = step.norm() <= 1e-12 * (1.0 + theta.norm());
    const bool flat = std::abs(current - next) <= 1e-15 * (1.0 + current);
    current = next;
    if (small_step || flat) {
      converged = true;
      ++iteration;
      break;
    }
  }
  const Eigen::Matrix3d P = metric(theta);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(P);
  const bool definite = theta.allFinite() && eig.eigenvalues().minCoeff() > 0;
  if (!converged || !definite) {
    return Error{fmt::format(
        "frosio did not converge: Gauss-Newton from the identity stopped after {} iterations with cost {:.3g} "
        "(started at {:.3g}){}; mean-centring (the default) or another method helps",
        iteration, current, initial_cost, definite ? "" : " and a metric that is not positive definite")};
  }
  Calibration cal = new_calibration(sensor, "frosio", options, g);
  cal.A = model::upper_cholesky(P);
  cal.b = origin + g * theta.tail<3>();
  cal.samples = static_cast<std::size_t>(x.cols());
  cal.stats.iterations = iteration;
  cal.stats.converged = true;
  cal.stats.norm_rms_before = norm_rms(x, g);
  cal.stats.norm_rms_after = norm_rms(x, cal);
  return cal;
}

}  // namespace triax
