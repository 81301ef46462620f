// The covariance of a robust least-squares fit (an M-estimator), from each residual's
// value r and gradient g at the optimum:
//     C = B^-1 M B^-1,   B = sum psi'(r) g g^T,   M = sum psi(r)^2 g g^T,
// with psi(r) = rho'(r^2) r for the loss rho (the square when there is none). Honest for
// the square and the robust losses alike, as long as the residuals are independent.
// `information` (sum rho' g g^T) says whether the fit is determined at all.
//
// Real residuals are not independent: a hand turns the sensor slowly, so a model error
// (iron nearby, a field not uniform over the path, non-linearity) shows as residuals
// correlated over seconds, which C cannot see. Given each residual's time block, the
// delete-a-block jackknife can: leaving block k out moves the optimum by one Newton step
//     d_k = (B - B_k)^-1 s_k,   s_k = sum over block k of psi g   (the whole score is 0),
// exact to first order in the residuals, and with (B - B_k) it keeps the leverage of a
// block that alone covers part of the sphere. Then
//     C_J = (G - 1) / G  sum_k (d_k - mean d)(d_k - mean d)^T.
// Internal header, shared by fit/mag_ml, fit/mag_planar, the gyroscope's turn fit and the
// accelerometer's pose jackknife; defined in sandwich_covariance.cpp, so that the dense
// decompositions it uses are compiled once, not in each fit.
#pragma once

#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

namespace triax::detail {

class SandwichCovariance {
 public:
  SandwichCovariance(int parameters, const ceres::LossFunction* loss, int blocks = 0);

  // `block`: the residual's time block, 0 .. blocks - 1 (ignored without blocks).
  void add(double r, const Eigen::VectorXd& g, int block = -1);

  // Every residual at once: their values r, their gradients as J's rows and each one's block
  // (empty: none). The sums of add, row by row, as matrix products (for 10^4 residuals of 9
  // parameters, a tenth of the time of four outer products a row).
  void add_rows(const Eigen::VectorXd& r, const Eigen::MatrixXd& J, std::span<const int> block = {});

  // The parameter the weakest direction moves most, when the information scaled to unit
  // diagonal is singular (smallest eigenvalue under `ratio` of the largest).
  std::optional<int> undetermined(double ratio = 1e-9) const;

  // B may lose definiteness where a robust loss flattens (Cauchy); the information stands in.
  Eigen::MatrixXd covariance() const;

  // sigma2 times the inverse of the information: the white-noise covariance of a least-squares
  // fit whose residual variance is sigma2; empty when the information is singular.
  std::optional<Eigen::MatrixXd> scaled_inverse_information(double sigma2) const;

  // The delete-a-block jackknife covariance; empty with fewer than 2 blocks holding
  // residuals, or where leaving a block out leaves the fit undetermined.
  std::optional<Eigen::MatrixXd> block_jackknife() const;

 private:
  // A residual's psi(r), psi'(r) and rho'(r^2) under the loss.
  struct Weights {
    double psi, dpsi, rho1;
  };
  Weights weights(double r) const;

  const ceres::LossFunction* loss_;
  Eigen::MatrixXd bread_, meat_, information_;
  std::vector<Eigen::MatrixXd> block_bread_;
  std::vector<Eigen::VectorXd> block_score_;
};

// The honest covariance: the jackknife's where it is larger, the white-noise one as the
// floor (the jackknife of G blocks is itself uncertain, with G - 1 degrees of freedom, and
// must not claim less than the noise alone gives). In the white one's metric W = L L^T the
// jackknife is L M L^T; M's eigenvalues below 1 are raised to 1:
//     C = L V max(Lambda, 1) V^T L^T,
// which is at least W and at least C_J in every direction.
Eigen::MatrixXd floor_covariance(const Eigen::MatrixXd& white, const Eigen::MatrixXd& jackknife);

}  // namespace triax::detail
