// The covariance of a robust least-squares fit (an M-estimator), from each residual's
// value r and gradient g at the optimum:
//     C = B^-1 M B^-1,   B = sum psi'(r) g g^T,   M = sum psi(r)^2 g g^T,
// with psi(r) = rho'(r^2) r for the loss rho (the square when there is none). Honest for
// the square and the robust losses alike. `information` (sum rho' g g^T) says whether the
// fit is determined at all. Internal header, shared by fit/mag_ml and fit/mag_planar.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <optional>

namespace triax::detail {

class SandwichCovariance {
 public:
  SandwichCovariance(int parameters, const ceres::LossFunction* loss)
      : loss_(loss), bread_(Eigen::MatrixXd::Zero(parameters, parameters)), meat_(bread_), information_(bread_) {}

  void add(double r, const Eigen::VectorXd& g) {
    const double s = r * r;
    double rho[3] = {s, 1, 0};
    if (loss_) loss_->Evaluate(s, rho);
    const double psi = rho[1] * r, dpsi = rho[1] + 2 * rho[2] * s;
    bread_.noalias() += dpsi * g * g.transpose();
    information_.noalias() += rho[1] * g * g.transpose();
    meat_.noalias() += psi * psi * g * g.transpose();
  }

  // The parameter the weakest direction moves most, when the information scaled to unit
  // diagonal is singular (smallest eigenvalue under `ratio` of the largest).
  std::optional<int> undetermined(double ratio = 1e-9) const {
    const Eigen::VectorXd d = information_.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(d.asDiagonal() * information_ * d.asDiagonal());
    const Eigen::VectorXd& lambda = eig.eigenvalues();
    if (lambda[0] > ratio * lambda[lambda.size() - 1]) return std::nullopt;
    int worst = 0;
    eig.eigenvectors().col(0).cwiseAbs().maxCoeff(&worst);
    return worst;
  }

  // B may lose definiteness where a robust loss flattens (Cauchy); the information stands in.
  Eigen::MatrixXd covariance() const {
    const auto n = bread_.rows();
    Eigen::LDLT<Eigen::MatrixXd> ldlt(bread_);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.vectorD().minCoeff() <= 0) {
      ldlt.compute(information_);
    }
    const Eigen::MatrixXd inverse = ldlt.solve(Eigen::MatrixXd::Identity(n, n));
    return inverse * meat_ * inverse;
  }

 private:
  const ceres::LossFunction* loss_;
  Eigen::MatrixXd bread_, meat_, information_;
};

}  // namespace triax::detail
