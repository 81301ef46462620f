#include "triax/fit/mag_ml.hpp"

#include <ceres/jet.h>
#include <ceres/loss_function.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <memory>

#include "test_helpers.hpp"
#include "triax/fit/ellipsoid_li.hpp"

namespace triax {
namespace {

// Samples h = (H + sigma n) u + b with u uniform on the directions allowed by `keep`:
// radial noise, the noise model whose likelihood the geometric residual is (the issue's
// bound var = 3 sigma^2 / N is for it).
template <class Keep>
Eigen::Matrix3Xd sphere(sim::Random& rng, int n, double H, const Eigen::Vector3d& b, double sigma, Keep keep) {
  Eigen::Matrix3Xd x(3, n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d u;
    do {
      u = rng.unit_vector();
    } while (!keep(u));
    x.col(i) = (H + sigma * rng.normal()) * u + b;
  }
  return x;
}

// Full sphere, radial noise sigma, N samples: the Cramer-Rao bound of the centre is
// var = 3 sigma^2 / N per axis. Over 20 seeds the RMS error must be within 1.2x of it,
// and the reported standard errors must explain the errors (RMS of error / SE in 0.7-1.5).
TEST(MagMl, CentreAtTheCramerRaoBoundWithHonestErrors) {
  const double H = 48, sigma = 0.3;
  const int n = 2000;
  const Eigen::Vector3d b_true(30, -12, 55);
  double sum_err2 = 0, sum_z2 = 0;
  int count = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    sim::Random rng(seed);
    const Eigen::Matrix3Xd x = sphere(rng, n, H, b_true, sigma, [](const Eigen::Vector3d&) { return true; });
    FitOptions fo;
    fo.reference = H;
    auto start = fit_li(Sensor::magnetometer, x, fo);
    ASSERT_TRUE(start) << start.error().message;
    auto cal = refine_ml(x, *start, {});
    ASSERT_TRUE(cal) << cal.error().message;
    ASSERT_TRUE(cal->b_std);
    for (int k = 0; k < 3; ++k) {
      const double e = cal->b[k] - b_true[k];
      sum_err2 += e * e;
      sum_z2 += (e / (*cal->b_std)[k]) * (e / (*cal->b_std)[k]);
      ++count;
    }
  }
  const double crb = std::sqrt(3 * sigma * sigma / n);
  const double rms = std::sqrt(sum_err2 / count);
  EXPECT_LT(rms / crb, 1.2) << "rms " << rms << " crb " << crb;
  const double z = std::sqrt(sum_z2 / count);
  EXPECT_GT(z, 0.7);
  EXPECT_LT(z, 1.5);
}

// The Cramer-Rao bound of b for these sample directions: the inverse Fisher information
// sum J J^T / sigma^2 of the residual at the true parameters (A = I, b), lower block.
Eigen::Vector3d centre_bound(const Eigen::Matrix3Xd& x, double H, const Eigen::Vector3d& b, double sigma) {
  using Jet = ceres::Jet<double, 9>;
  Eigen::Matrix<double, 9, 9> fisher = Eigen::Matrix<double, 9, 9>::Zero();
  const double truth[9] = {1, 0, 0, 1, 0, 1, b[0], b[1], b[2]};
  Jet upper[6], centre[3], r;
  for (int k = 0; k < 6; ++k) upper[k] = Jet(truth[k], k);
  for (int k = 0; k < 3; ++k) centre[k] = Jet(truth[6 + k], 6 + k);
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    GeometricResidual{x.col(i), H}(upper, centre, &r);
    fisher += r.v * r.v.transpose() / (sigma * sigma);
  }
  const Eigen::Matrix<double, 9, 9> crb = fisher.inverse();
  return crb.diagonal().tail<3>().cwiseSqrt();
}

// Samples from one hemisphere only: the algebraic fit is biased there. The geometric
// fit must beat it and stay within 1.2x of the Cramer-Rao bound for those directions.
// (With the residual in calibrated units this failed: 0.53 uT RMS against a bound of
// 0.19, b_z off by -0.45 whatever N; hence the raw-space residual.)
TEST(MagMl, HemisphereAtTheBoundAndBetterThanLi) {
  const double H = 48, sigma = 0.5;
  const Eigen::Vector3d b_true(20, 40, -10);
  double li_err = 0, ml_err = 0, bound = 0;
  const int seeds = 20;
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    sim::Random rng(seed);
    const Eigen::Matrix3Xd x = sphere(rng, 1500, H, b_true, sigma, [](const Eigen::Vector3d& u) { return u.z() > 0; });
    FitOptions fo;
    fo.reference = H;
    auto start = fit_li(Sensor::magnetometer, x, fo);
    ASSERT_TRUE(start);
    auto cal = refine_ml(x, *start, {});
    ASSERT_TRUE(cal);
    li_err += (start->b - b_true).squaredNorm();
    ml_err += (cal->b - b_true).squaredNorm();
    bound += centre_bound(x, H, b_true, sigma).squaredNorm();
  }
  const double ml = std::sqrt(ml_err / seeds), li = std::sqrt(li_err / seeds), crb = std::sqrt(bound / seeds);
  EXPECT_LT(ml, li) << "ml " << ml << " li " << li;
  EXPECT_LT(ml, 1.2 * crb) << "ml " << ml << " crb " << crb;
}

// 2 % wild samples: with a robust loss the centre stays within 1.5x of the clean error.
TEST(MagMl, RobustLossShrugsOffOutliers) {
  const double H = 48, sigma = 0.3;
  const Eigen::Vector3d b_true(5, 5, 5);
  double clean = 0, dirty = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    sim::Random rng(seed);
    Eigen::Matrix3Xd x = sphere(rng, 3000, H, b_true, sigma, [](const Eigen::Vector3d&) { return true; });
    FitOptions fo;
    fo.reference = H;
    auto start = fit_li(Sensor::magnetometer, x, fo);
    auto cal = refine_ml(x, *start, {});
    ASSERT_TRUE(cal);
    clean += (cal->b - b_true).squaredNorm();
    for (int i = 0; i < 60; ++i) x.col(i * 50) += rng.normal3(40.0);  // a motor nearby
    auto dirty_start = fit_li(Sensor::magnetometer, x, fo);
    ASSERT_TRUE(dirty_start);
    MlOptions robust;
    robust.loss = RobustLoss::cauchy;
    auto r = refine_ml(x, *dirty_start, robust);
    ASSERT_TRUE(r) << r.error().message;
    dirty += (r->b - b_true).squaredNorm();
  }
  EXPECT_LT(std::sqrt(dirty), 1.5 * std::sqrt(clean)) << "dirty " << std::sqrt(dirty) << " clean " << std::sqrt(clean);
}

// The one-step delete-a-block jackknife against the real thing: each block left out and the
// fit solved again. On samples with a slow disturbance (so the jackknife exceeds the white
// floor) the offsets' standard errors agree within 10 %.
TEST(MagMl, OneStepJackknifeMatchesRefits) {
  sim::Random rng(3);
  const double H = 48;
  const Eigen::Vector3d b_true(30, -12, 55);
  const int n = 6000, G = 12;
  // A slow tumble: the direction wanders, so each block covers its own part of the sphere.
  Eigen::Matrix3Xd x(3, n);
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();
  for (int i = 0; i < n; ++i) {
    u = (u + 0.05 * rng.unit_vector()).normalized();
    const double t = i / 100.0;
    x.col(i) =
        H * u + b_true + rng.normal3(0.3) + Eigen::Vector3d(std::sin(t / 1.3), std::cos(t / 2.1), std::sin(t / 0.9));
  }
  std::vector<int> block(n);
  for (int i = 0; i < n; ++i) block[static_cast<std::size_t>(i)] = i * G / n;
  FitOptions fo;
  fo.reference = H;
  auto start = fit_li(Sensor::magnetometer, x, fo);
  ASSERT_TRUE(start) << start.error().message;
  MlOptions mo;
  mo.loss = RobustLoss::huber;
  auto fit = fit_ml(x, *start, mo, block);
  ASSERT_TRUE(fit) << fit.error().message;
  ASSERT_EQ(fit->jackknife_blocks, G);
  // The refits keep the full fit's loss scale, as the one-step jackknife does.
  mo.loss_scale = fit->loss_scale;
  std::vector<Eigen::Vector3d> moved;
  for (int k = 0; k < G; ++k) {
    std::vector<Eigen::Index> rest;
    for (int i = 0; i < n; ++i) {
      if (block[static_cast<std::size_t>(i)] != k) rest.push_back(i);
    }
    auto refit = fit_ml(x(Eigen::all, rest), fit->calibration, mo);
    ASSERT_TRUE(refit) << refit.error().message;
    moved.push_back(refit->calibration.b);
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& b : moved) mean += b / G;
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  for (const auto& b : moved) var += (b - mean).cwiseAbs2();
  const Eigen::Vector3d refit_std = ((G - 1.0) / G * var).cwiseSqrt();
  const Eigen::Vector3d white = fit->covariance_white.diagonal().tail<3>().cwiseSqrt();
  for (int k = 0; k < 3; ++k) {
    ASSERT_GT(refit_std[k], 2 * white[k]) << "the disturbance should dominate the noise";
    EXPECT_NEAR((*fit->calibration.b_std)[k] / refit_std[k], 1.0, 0.1) << "axis " << k;
  }
}

// The solver stops at the minimum of the stated cost C = 1/2 sum rho(r^2) with r the
// geometric residual, for every model and loss, on a soft-iron ellipsoid with outliers:
// the score (C's gradient, by Jets through GeometricResidual, apart from the solver's own
// derivatives) is within its noise's sd times sqrt(tolerance N) of zero, 3x, the most a
// last step that lowered C by under `tolerance` of it leaves (z^2 / 2 of the noise
// variance against tolerance N / 2 of it).
TEST(MagMl, StopsAtTheMinimumOfTheCost) {
  sim::Random rng(11);
  const double H = 48;
  const Eigen::Vector3d b_true(30, -12, 55);
  Eigen::Matrix3d T;
  T << 1.1, 0.05, -0.02, 0.05, 0.92, 0.03, -0.02, 0.03, 1.04;
  const int n = 5000;
  Eigen::Matrix3Xd x(3, n);
  for (int i = 0; i < n; ++i) x.col(i) = T * (H * rng.unit_vector()) + b_true + rng.normal3(0.3);
  for (int i = 0; i < n; i += 97) x.col(i) += rng.normal3(20);
  FitOptions fo;
  fo.reference = H;
  auto start = fit_li(Sensor::magnetometer, x, fo);
  ASSERT_TRUE(start) << start.error().message;
  for (MagModel model : {MagModel::hard, MagModel::diagonal, MagModel::full}) {
    for (RobustLoss loss : {RobustLoss::none, RobustLoss::huber, RobustLoss::cauchy}) {
      MlOptions mo;
      mo.model = model;
      mo.loss = loss;
      auto fit = fit_ml(x, *start, mo);
      ASSERT_TRUE(fit) << fit.error().message;
      const Eigen::Matrix3d& A = fit->calibration.A;
      using Jet = ceres::Jet<double, 9>;
      Jet upper[6], b[3];
      const double entries[6] = {A(0, 0), A(0, 1), A(0, 2), A(1, 1), A(1, 2), A(2, 2)};
      for (int k = 0; k < 6; ++k) upper[k] = Jet(entries[k], k);
      for (int k = 0; k < 3; ++k) b[k] = Jet(fit->calibration.b[k], 6 + k);
      std::unique_ptr<ceres::LossFunction> rho;
      if (loss == RobustLoss::huber) rho = std::make_unique<ceres::HuberLoss>(fit->loss_scale);
      if (loss == RobustLoss::cauchy) rho = std::make_unique<ceres::CauchyLoss>(fit->loss_scale);
      Eigen::Matrix<double, 9, 1> score = Eigen::Matrix<double, 9, 1>::Zero(), spread = score;
      for (int i = 0; i < n; ++i) {
        Jet r;
        GeometricResidual{x.col(i), fit->calibration.reference}(upper, b, &r);
        double d[3] = {r.a * r.a, 1, 0};
        if (rho) rho->Evaluate(r.a * r.a, d);
        const Eigen::Matrix<double, 9, 1> psi_g = d[1] * r.a * r.v;
        score += psi_g;
        spread += psi_g.cwiseAbs2();
      }
      // The model's own parameters: the diagonal entries (one scale for hard) and b.
      std::vector<std::pair<double, double>> components;
      if (model == MagModel::full) {
        for (int k = 0; k < 6; ++k) components.push_back({score[k], spread[k]});
      } else if (model == MagModel::diagonal) {
        for (int k : {0, 3, 5}) components.push_back({score[k], spread[k]});
      } else {
        components.push_back({score[0] + score[3] + score[5], spread[0] + spread[3] + spread[5]});
      }
      for (int k = 6; k < 9; ++k) components.push_back({score[k], spread[k]});
      for (const auto& [value, variance] : components) {
        EXPECT_LT(std::abs(value), 3 * std::sqrt(mo.tolerance * n * variance))
            << to_string(model) << " " << to_string(loss);
      }
    }
  }
}

}  // namespace
}  // namespace triax
