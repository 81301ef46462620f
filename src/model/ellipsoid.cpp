#include "triax/model/ellipsoid.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>

namespace triax::model {

double Ellipsoid::mean_radius() const { return std::sqrt(C) * std::pow(M.determinant(), -1.0 / 6.0); }

Eigen::Vector3d Ellipsoid::semi_axes() const {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M);
  return (C / eig.eigenvalues().array()).sqrt();
}

Expected<Ellipsoid> ellipsoid_from_quadric(const Eigen::Matrix3d& M_in, const Eigen::Vector3d& n_in, double d_in) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(M_in);
  const Eigen::Vector3d lambda = eig.eigenvalues();
  double sign = 1.0;
  if (lambda.maxCoeff() <= 0) sign = -1.0;
  const Eigen::Vector3d l = sign * lambda;
  if (!(l.minCoeff() > 1e-12 * l.cwiseAbs().maxCoeff())) {
    return Error{
        "the fitted quadric is not an ellipsoid (its quadratic part is not definite): "
        "the samples do not cover enough orientations"};
  }
  Ellipsoid e;
  e.M = sign * M_in;
  const Eigen::Vector3d n = sign * n_in;
  const double d = sign * d_in;
  e.centre = -e.M.ldlt().solve(n);
  e.C = e.centre.dot(e.M * e.centre) - d;
  if (!(e.C > 0) || !std::isfinite(e.C)) {
    return Error{"the fitted quadric is an empty or degenerate ellipsoid (level <= 0)"};
  }
  return e;
}

Eigen::Matrix3d sqrt_spd(const Eigen::Matrix3d& G) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(G);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
}

Eigen::Matrix3d upper_cholesky(const Eigen::Matrix3d& G) {
  // G = L L^T, so U = L^T gives U^T U = G.
  return Eigen::LLT<Eigen::Matrix3d>(G).matrixL().transpose();
}

}  // namespace triax::model
