// rho(s), rho'(s) and rho''(s) of a residual's robust loss (s its square), as Ceres' loss
// functions give them. Huber's, the default, is evaluated here, inline: a fit evaluates it
// 10^5-10^6 times, and through Ceres' virtual Evaluate the call cost more than the
// arithmetic. The same operations in the same order as ceres::HuberLoss, so the same bits
// (a test holds them to it). Cauchy's goes through Ceres. Internal header.
#pragma once

#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "triax/core/mag_model.hpp"

namespace triax::detail {

class LossRho {
 public:
  LossRho() = default;  // none: rho(s) = s
  LossRho(RobustLoss loss, double scale) {
    if (loss == RobustLoss::huber) {
      a_ = scale, b_ = scale * scale, two_a_ = 2.0 * scale;
      ceres_ = std::make_shared<ceres::HuberLoss>(scale);
    } else if (loss == RobustLoss::cauchy) {
      ceres_ = std::make_shared<ceres::CauchyLoss>(scale);
    }
  }

  bool none() const { return ceres_ == nullptr; }
  bool huber() const { return a_ > 0; }
  // The same loss as Ceres' (null: none), for what takes one.
  const ceres::LossFunction* ceres() const { return ceres_.get(); }

  void operator()(double s, double rho[3]) const {
    if (a_ > 0) {
      if (s > b_) {  // beyond the scale: linear in |r|
        const double r = std::sqrt(s);
        rho[0] = 2.0 * a_ * r - b_;  // (2 a) r - b
        rho[1] = std::max(std::numeric_limits<double>::min(), a_ / r);
        rho[2] = -rho[1] / (2.0 * s);
      } else {
        rho[0] = s, rho[1] = 1.0, rho[2] = 0.0;
      }
    } else if (ceres_) {
      ceres_->Evaluate(s, rho);
    } else {
      rho[0] = s, rho[1] = 1.0, rho[2] = 0.0;
    }
  }

  // Huber's only: rho(r_i^2) and sqrt(rho'(r_i^2)) (Triggs' scaling of the residual and its
  // row: Huber's rho'' is never positive) for the m residuals r, both regions computed and
  // one chosen (which region a residual is in is a coin toss for a model that misfits, and
  // a mispredicted branch cost more than the other region's arithmetic). The bits of
  // operator() and std::sqrt.
  static constexpr Eigen::Index kMaxStretch = 256;  // m at most: the stretch's arrays on the stack
  void huber_values(const double* r, Eigen::Index m, double* rho0, double* root_rho1) const {
    using Map = Eigen::Map<Eigen::ArrayXd>;
    using Values = Eigen::Array<double, Eigen::Dynamic, 1, 0, kMaxStretch, 1>;
    const Eigen::Map<const Eigen::ArrayXd> x(r, m);
    const Values s = x * x;
    const Values root = s.sqrt();
    const auto beyond = s > b_;
    Map(rho0, m) = beyond.select(two_a_ * root - b_, s);
    // max(rho', DBL_MIN) as Ceres takes it (they differ only for a NaN, which is never beyond).
    const Values rho1 = (a_ / root).max(std::numeric_limits<double>::min());
    Map(root_rho1, m) = beyond.select(rho1.sqrt(), 1.0);
  }

 private:
  std::shared_ptr<const ceres::LossFunction> ceres_;
  double a_ = 0, b_ = 0;  // Huber's scale and its square, as Ceres names them; 0: not Huber
  double two_a_ = 0;
};

}  // namespace triax::detail
