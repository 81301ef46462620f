#include "triax/quality/heading_error.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "test_helpers.hpp"
#include "triax/fit/ellipsoid_li.hpp"
#include "triax/fit/mag_ml.hpp"

namespace triax {
namespace {

// The prediction is honest: at the worst direction it names, the true heading errors
// over 20 seeds have an RMS of 0.7-1.5 predicted sigmas. A is upper-triangular in the
// truth, so the fit's frame is the truth's and no rotation hides in the comparison.
void expect_honest(bool hemisphere) {
  Eigen::Matrix3d A;
  A << 1.05, 0.03, -0.02, 0, 0.95, 0.04, 0, 0, 1.0;
  const Eigen::Matrix3d A_inv = A.inverse();
  const Eigen::Vector3d b(12, -30, 7);
  const double H = 48, noise = 0.5;
  double z2 = 0, mean_deg = 0;
  const int seeds = 20;
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    sim::Random rng(seed);
    Eigen::Matrix3Xd x = test::ellipsoid_points(rng, 3000, A_inv, b, H, noise);
    if (hemisphere) {
      Eigen::Index n = 0;
      for (Eigen::Index i = 0; i < x.cols(); ++i) {
        if ((A * (x.col(i) - b)).z() > 0) x.col(n++) = x.col(i);
      }
      x.conservativeResize(3, n);
    }
    FitOptions fo;
    fo.reference = H;
    auto start = fit_li(Sensor::magnetometer, x, fo);
    ASSERT_TRUE(start) << start.error().message;
    auto fit = fit_ml(x, *start, {});
    ASSERT_TRUE(fit) << fit.error().message;
    const HeadingErrorPrediction p = predict_heading_error(fit->calibration, fit->covariance);
    ASSERT_GT(p.deg, 0);
    EXPECT_NEAR(p.field.dot(p.vertical), 0, 1e-9);
    const Eigen::Vector3d raw = A_inv * (H * p.field) + b;
    const double error_rad = p.vertical.dot(fit->calibration.apply(raw) - H * p.field) / H;
    const double z = error_rad * 180 / M_PI / p.deg;
    z2 += z * z;
    mean_deg += p.deg / seeds;
  }
  const double rms = std::sqrt(z2 / seeds);
  EXPECT_GT(rms, 0.7) << "predicted " << mean_deg << " deg";
  EXPECT_LT(rms, 1.5) << "predicted " << mean_deg << " deg";
}

TEST(HeadingError, HonestOnTheFullSphere) { expect_honest(false); }
TEST(HeadingError, HonestOnAHemisphere) { expect_honest(true); }

// More samples, less error: the prediction shrinks as 1 / sqrt(N).
TEST(HeadingError, ShrinksWithTheSamples) {
  const Eigen::Matrix3d A_inv = Eigen::Matrix3d::Identity();
  const Eigen::Vector3d b(1, 2, 3);
  double deg[2];
  int k = 0;
  for (int n : {1000, 16000}) {
    sim::Random rng(3);
    const Eigen::Matrix3Xd x = test::ellipsoid_points(rng, n, A_inv, b, 48, 0.3);
    FitOptions fo;
    fo.reference = 48;
    auto fit = fit_ml(x, *fit_li(Sensor::magnetometer, x, fo), {});
    ASSERT_TRUE(fit);
    deg[k++] = predict_heading_error(fit->calibration, fit->covariance).deg;
  }
  EXPECT_NEAR(deg[0] / deg[1], 4.0, 0.6);
}

}  // namespace
}  // namespace triax
