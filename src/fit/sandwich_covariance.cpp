#include "sandwich_covariance.hpp"

#include <Eigen/Dense>

#include "normal_equations.hpp"

namespace triax::detail {

namespace {

// m^-1, through the fallback's where m is not positive definite.
Eigen::MatrixXd inverse_of(const Eigen::MatrixXd& m, const Eigen::MatrixXd& fallback) {
  const auto n = m.rows();
  Eigen::LDLT<Eigen::MatrixXd> ldlt(m);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.vectorD().minCoeff() <= 0) ldlt.compute(fallback);
  return ldlt.solve(Eigen::MatrixXd::Identity(n, n));
}

}  // namespace

SandwichCovariance::SandwichCovariance(int parameters, const ceres::LossFunction* loss, int blocks)
    : loss_(loss),
      bread_(Eigen::MatrixXd::Zero(parameters, parameters)),
      meat_(bread_),
      information_(bread_),
      block_bread_(static_cast<std::size_t>(blocks), bread_),
      block_score_(static_cast<std::size_t>(blocks), Eigen::VectorXd::Zero(parameters)) {}

void SandwichCovariance::add(double r, const Eigen::VectorXd& g, int block) {
  const Weights w = weights(r);
  bread_.noalias() += w.dpsi * g * g.transpose();
  information_.noalias() += w.rho1 * g * g.transpose();
  meat_.noalias() += w.psi * w.psi * g * g.transpose();
  if (block >= 0 && static_cast<std::size_t>(block) < block_score_.size()) {
    block_bread_[static_cast<std::size_t>(block)].noalias() += w.dpsi * g * g.transpose();
    block_score_[static_cast<std::size_t>(block)].noalias() += w.psi * g;
  }
}

void SandwichCovariance::add_rows(const Eigen::VectorXd& r, const Eigen::MatrixXd& J, std::span<const int> block) {
  const Eigen::Index n = r.size();
  Eigen::VectorXd dpsi(n), rho1(n), psi(n), psi2(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Weights w = weights(r[i]);
    psi[i] = w.psi, dpsi[i] = w.dpsi, rho1[i] = w.rho1, psi2[i] = w.psi * w.psi;
  }
  Eigen::MatrixXd gram;
  weighted_gram(J, dpsi, gram);
  bread_ += gram;
  weighted_gram(J, rho1, gram);
  information_ += gram;
  weighted_gram(J, psi2, gram);
  meat_ += gram;
  if (block.empty() || block_score_.empty()) return;
  // Each row into its block's sums (the lower half, then mirrored): one pass, no copy of
  // J sorted by block.
  const auto blocks = static_cast<int>(block_score_.size());
  const Eigen::Index p = J.cols();
  for (Eigen::Index i = 0; i < n; ++i) {
    const int k = block[static_cast<std::size_t>(i)];
    if (k < 0 || k >= blocks) continue;
    Eigen::MatrixXd& bread = block_bread_[static_cast<std::size_t>(k)];
    Eigen::VectorXd& score = block_score_[static_cast<std::size_t>(k)];
    for (Eigen::Index a = 0; a < p; ++a) {
      const double weighted = dpsi[i] * J(i, a);
      for (Eigen::Index b = 0; b <= a; ++b) bread(a, b) += weighted * J(i, b);
      score[a] += psi[i] * J(i, a);
    }
  }
  for (auto& bread : block_bread_) bread.triangularView<Eigen::StrictlyUpper>() = bread.transpose();
}

std::optional<int> SandwichCovariance::undetermined(double ratio) const {
  const Eigen::VectorXd d = information_.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(d.asDiagonal() * information_ * d.asDiagonal());
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  if (lambda[0] > ratio * lambda[lambda.size() - 1]) return std::nullopt;
  int worst = 0;
  eig.eigenvectors().col(0).cwiseAbs().maxCoeff(&worst);
  return worst;
}

Eigen::MatrixXd SandwichCovariance::covariance() const {
  const Eigen::MatrixXd inverse = inverse_of(bread_, information_);
  return inverse * meat_ * inverse;
}

std::optional<Eigen::MatrixXd> SandwichCovariance::scaled_inverse_information(double sigma2) const {
  Eigen::LDLT<Eigen::MatrixXd> ldlt(information_);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.vectorD().minCoeff() <= 0) return std::nullopt;
  return Eigen::MatrixXd(sigma2 * ldlt.solve(Eigen::MatrixXd::Identity(information_.rows(), information_.cols())));
}

std::optional<Eigen::MatrixXd> SandwichCovariance::block_jackknife() const {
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

SandwichCovariance::Weights SandwichCovariance::weights(double r) const {
  const double s = r * r;
  double rho[3] = {s, 1, 0};
  if (loss_) loss_->Evaluate(s, rho);
  return {rho[1] * r, rho[1] + 2 * rho[2] * s, rho[1]};
}

Eigen::MatrixXd floor_covariance(const Eigen::MatrixXd& white, const Eigen::MatrixXd& jackknife) {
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
