// Ellipsoids as calibrations.
//
// A quadric  x^T M x + 2 n^T x + d = 0  with M symmetric positive definite is the
// ellipsoid (x - c)^T M (x - c) = C, where, by completing the square,
//   c = -M^-1 n,     C = c^T M c - d = n^T M^-1 n - d.
// (The paper prints both with wrong signs and factors; this is the derivation the
// tests check.) Its semi-axes are sqrt(C / lambda_i(M)) and their geometric mean is
//   R = sqrt(C) det(M)^(-1/6).
// Any A with A^T A = (H^2 / C) M maps the ellipsoid onto the sphere of radius H.
#pragma once

#include <Eigen/Core>

#include "triax/core/expected.hpp"

namespace triax::model {

struct Ellipsoid {
  Eigen::Matrix3d M;  // shape, positive definite
  Eigen::Vector3d centre;
  double C = 1.0;  // level: (x - c)^T M (x - c) = C

  double mean_radius() const;  // geometric mean of the semi-axes
  Eigen::Vector3d semi_axes() const;
  // The metric G = M / C, so that (x - c)^T G (x - c) = 1.
  Eigen::Matrix3d unit_metric() const { return M / C; }
};

// From the quadric coefficients; an Error when they do not describe an ellipsoid.
// The overall sign of (M, n, d) does not matter.
Expected<Ellipsoid> ellipsoid_from_quadric(const Eigen::Matrix3d& M, const Eigen::Vector3d& n, double d);

// Symmetric square root of a symmetric positive definite matrix.
Eigen::Matrix3d sqrt_spd(const Eigen::Matrix3d& G);
// Upper-triangular U with U^T U = G and a positive diagonal (G positive definite).
Eigen::Matrix3d upper_cholesky(const Eigen::Matrix3d& G);

}  // namespace triax::model
