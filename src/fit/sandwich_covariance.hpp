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
// Internal header, shared by fit/mag_ml and fit/mag_planar.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <optional>
#include <span>
#include <vector>

namespace triax::detail {

class SandwichCovariance {
 public:
  SandwichCovariance(int parameters, const ceres::LossFunction* loss, int blocks = 0)
      : loss_(loss),
        bread_(Eigen::MatrixXd::Zero(parameters, parameters)),
        meat_(bread_),
        information_(bread_),
        block_bread_(static_cast<std::size_t>(blocks), bread_),
        block_score_(static_cast<std::size_t>(blocks), Eigen::VectorXd::Zero(parameters)) {}

  // `block`: the residual's time block, 0 .. blocks - 1 (ignored without blocks).
  void add(double r, const Eigen::VectorXd& g, int block = -1) {
    const Weights w = weights(r);
    bread_.noalias() += w.dpsi * g * g.transpose();
    information_.noalias() += w.rho1 * g * g.transpose();
    meat_.noalias() += w.psi * w.psi * g * g.transpose();
    if (block >= 0 && static_cast<std::size_t>(block) < block_score_.size()) {
      block_bread_[static_cast<std::size_t>(block)].noalias() += w.dpsi * g * g.transpose();
      block_score_[static_cast<std::size_t>(block)].noalias() += w.psi * g;
    }
  }

  // Every residual at once: their values r, their gradients as J's rows and each one's block
  // (empty: none). The sums of add, row by row, as matrix products (for 10^4 residuals of 9
  // parameters, a tenth of the time of four outer products a row).
  void add_rows(const Eigen::VectorXd& r, const Eigen::MatrixXd& J, std::span<const int> block = {}) {
    const Eigen::Index n = r.size();
    Eigen::VectorXd dpsi(n), rho1(n), psi(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Weights w = weights(r[i]);
      psi[i] = w.psi, dpsi[i] = w.dpsi, rho1[i] = w.rho1;
    }
    Eigen::MatrixXd weighted = dpsi.asDiagonal() * J;
    bread_.noalias() += J.transpose() * weighted;
    weighted = rho1.asDiagonal() * J;
    information_.noalias() += J.transpose() * weighted;
    weighted = psi.cwiseAbs2().asDiagonal() * J;
    meat_.noalias() += J.transpose() * weighted;
    if (block.empty() || block_score_.empty()) return;
    // The rows of each block together (a counting sort), then a product a block.
    const auto blocks = static_cast<int>(block_score_.size());
    std::vector<Eigen::Index> start(static_cast<std::size_t>(blocks) + 1, 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      const int k = block[static_cast<std::size_t>(i)];
      if (k >= 0 && k < blocks) ++start[static_cast<std::size_t>(k) + 1];
    }
    for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
    std::vector<Eigen::Index> order(static_cast<std::size_t>(start.back()));
    std::vector<Eigen::Index> next(start.begin(), start.end() - 1);
    for (Eigen::Index i = 0; i < n; ++i) {
      const int k = block[static_cast<std::size_t>(i)];
      if (k >= 0 && k < blocks) order[static_cast<std::size_t>(next[static_cast<std::size_t>(k)]++)] = i;
    }
    const Eigen::MatrixXd sorted = J(order, Eigen::all);
    const Eigen::VectorXd sorted_dpsi = dpsi(order), sorted_psi = psi(order);
    weighted = sorted_dpsi.asDiagonal() * sorted;
    for (std::size_t k = 0; k < block_score_.size(); ++k) {
      const Eigen::Index first = start[k], rows = start[k + 1] - start[k];
      if (rows == 0) continue;
      block_bread_[k].noalias() += sorted.middleRows(first, rows).transpose() * weighted.middleRows(first, rows);
      block_score_[k].noalias() += sorted.middleRows(first, rows).transpose() * sorted_psi.segment(first, rows);
    }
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
    const Eigen::MatrixXd inverse = inverse_of(bread_, information_);
    return inverse * meat_ * inverse;
  }

  // sigma2 times the inverse of the information: the white-noise covariance of a least-squares
  // fit whose residual variance is sigma2; empty when the information is singular.
  std::optional<Eigen::MatrixXd> scaled_inverse_information(double sigma2) const {
    Eigen::LDLT<Eigen::MatrixXd> ldlt(information_);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.vectorD().minCoeff() <= 0) return std::nullopt;
    return Eigen::MatrixXd(sigma2 * ldlt.solve(Eigen::MatrixXd::Identity(information_.rows(), information_.cols())));
  }

  // The delete-a-block jackknife covariance; empty with fewer than 2 blocks holding
  // residuals, or where leaving a block out leaves the fit undetermined.
  std::optional<Eigen::MatrixXd> block_jackknife() const {
    const auto n = bread_.rows();
    std::vector<Eigen::VectorXd> moves;
    for (std::size_t k = 0; k < block_score_.size(); ++k) {
      if (block_bread_[k].isZero(0)) continue;  // an empty block
      const Eigen::MatrixXd rest = bread_ - block_bread_[k];
      Eigen::LDLT<Eigen::MatrixXd> ldlt(rest);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.vectorD().minCoeff() <= 0) return std::nullopt;
      moves.push_back(ldlt.solve(block_score_[k]));
    }
    const auto G = static_cast<double>(moves.size());
    if (moves.size() < 2) return std::nullopt;
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(n);
    for (const auto& d : moves) mean += d / G;
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(n, n);
    for (const auto& d : moves) C.noalias() += (d - mean) * (d - mean).transpose();
    return Eigen::MatrixXd((G - 1) / G * C);
  }

 private:
  // A residual's psi(r), psi'(r) and rho'(r^2) under the loss.
  struct Weights {
    double psi, dpsi, rho1;
  };
  Weights weights(double r) const {
    const double s = r * r;
    double rho[3] = {s, 1, 0};
    if (loss_) loss_->Evaluate(s, rho);
    return {rho[1] * r, rho[1] + 2 * rho[2] * s, rho[1]};
  }

  static Eigen::MatrixXd inverse_of(const Eigen::MatrixXd& m, const Eigen::MatrixXd& fallback) {
    const auto n = m.rows();
    Eigen::LDLT<Eigen::MatrixXd> ldlt(m);
    if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.vectorD().minCoeff() <= 0) ldlt.compute(fallback);
    return ldlt.solve(Eigen::MatrixXd::Identity(n, n));
  }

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
inline Eigen::MatrixXd floor_covariance(const Eigen::MatrixXd& white, const Eigen::MatrixXd& jackknife) {
  const Eigen::LLT<Eigen::MatrixXd> llt(white);
  if (llt.info() != Eigen::Success) return white;
  const Eigen::MatrixXd L = llt.matrixL();
  const Eigen::MatrixXd Li = L.triangularView<Eigen::Lower>().solve(Eigen::MatrixXd::Identity(L.rows(), L.cols()));
  const Eigen::MatrixXd M = Li * jackknife * Li.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (M + M.transpose()));
  const Eigen::MatrixXd V = eig.eigenvectors();
  const Eigen::VectorXd lambda = eig.eigenvalues().cwiseMax(1.0);
  const Eigen::MatrixXd LV = L * V;
  return LV * lambda.asDiagonal() * LV.transpose();
}

}  // namespace triax::detail
