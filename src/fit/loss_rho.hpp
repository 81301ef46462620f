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

#include "../core/has_avx2.hpp"
#include "triax/core/mag_model.hpp"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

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
  // row: Huber's rho'' is never positive) for the m residuals r. Four at a time where the
  // processor has AVX2, both regions computed and one chosen (which region a residual is in
  // is a coin toss for a model that misfits, and a mispredicted branch cost more than the
  // other region's arithmetic); the rest one at a time. The bits of operator() and std::sqrt.
  static constexpr Eigen::Index kMaxStretch = 256;  // the stretches callers pass at most
  void huber_values(const double* r, Eigen::Index m, double* rho0, double* root_rho1) const {
    Eigen::Index i = 0;
#if defined(__SSE2__)
    if (has_avx2()) i = huber_values_avx2(r, m, rho0, root_rho1);
#endif
    for (; i < m; ++i) {
      double rho[3];
      (*this)(r[i] * r[i], rho);
      rho0[i] = rho[0];
      root_rho1[i] = std::sqrt(rho[1]);  // an inlier's rho' is 1, its root 1
    }
  }

 private:
#if defined(__SSE2__)
  // How many were done (the rest, fewer than four, are left; returned, not passed on in a
  // tail call, so that the compiler's vzeroupper comes first). target("avx2") without "fma".
  __attribute__((target("avx2"))) Eigen::Index huber_values_avx2(const double* r, Eigen::Index m, double* rho0,
                                                                 double* root_rho1) const {
    const __m256d a = _mm256_set1_pd(a_), b = _mm256_set1_pd(b_), two_a = _mm256_set1_pd(two_a_);
    const __m256d one = _mm256_set1_pd(1.0), least = _mm256_set1_pd(std::numeric_limits<double>::min());
    Eigen::Index i = 0;
    for (; i + 4 <= m; i += 4) {
      const __m256d x = _mm256_loadu_pd(r + i);
      const __m256d s = _mm256_mul_pd(x, x);
      const __m256d root = _mm256_sqrt_pd(s);
      const __m256d beyond = _mm256_cmp_pd(s, b, _CMP_GT_OQ);
      _mm256_storeu_pd(rho0 + i, _mm256_blendv_pd(s, _mm256_sub_pd(_mm256_mul_pd(two_a, root), b), beyond));
      // max(DBL_MIN, rho'): where a residual is beyond, rho' is a number (no NaN to order).
      const __m256d rho1 = _mm256_max_pd(least, _mm256_div_pd(a, root));
      _mm256_storeu_pd(root_rho1 + i, _mm256_blendv_pd(one, _mm256_sqrt_pd(rho1), beyond));
    }
    return i;
  }
#endif

  std::shared_ptr<const ceres::LossFunction> ceres_;
  double a_ = 0, b_ = 0;  // Huber's scale and its square, as Ceres names them; 0: not Huber
  double two_a_ = 0;
};

}  // namespace triax::detail
