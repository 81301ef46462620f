#include "triax/fit/accel_norm.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "test_helpers.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/model/ellipsoid.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

// 24 random still poses joined by turns.
sim::SimulationOptions random_poses(std::uint64_t seed) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::multi_position;
  o.seed = seed;
  o.poses = 24;
  return o;
}

// Arbitrary poses: A^T A and b from |A (a - b)| = g. With N still samples and 9
// parameters each parameter's standard deviation is about sigma sqrt(9 / N); allow 8.
TEST(AccelNorm, RecoversTheMetricAndBiasFromRandomPoses) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const sim::SimulationOptions o = random_poses(seed);
    auto simulation = sim::simulate(o);
    ASSERT_TRUE(simulation);
    const io::Recording rec = sim::to_recording(*simulation);
    CalibrateOptions co;
    auto run = calibrate(rec, Sensor::accelerometer, co);
    ASSERT_TRUE(run) << run.error().message;
    const Calibration& cal = run->calibration;
    EXPECT_EQ(cal.method, "norm") << "auto picks norm for arbitrary poses";
    EXPECT_TRUE(cal.stats.converged);
    const Calibration& truth = *simulation->truth[Sensor::accelerometer];
    const double tol = 8 * o.accel_noise * std::sqrt(9.0 / static_cast<double>(cal.samples));
    EXPECT_LT(test::metric_error(cal.A, truth.A), 2 * tol) << seed;  // A^T A: two factors of A
    EXPECT_LT((cal.b - truth.b).cwiseAbs().maxCoeff(), tol) << seed;
    // Upper-triangular with a positive diagonal.
    EXPECT_EQ(cal.A(1, 0), 0.0);
    EXPECT_EQ(cal.A(2, 0), 0.0);
    EXPECT_EQ(cal.A(2, 1), 0.0);
    EXPECT_GT(cal.A.diagonal().minCoeff(), 0.0);
    // The reported standard errors explain the error.
    ASSERT_TRUE(cal.b_std);
    EXPECT_LT(((cal.b - truth.b).array() / cal.b_std->array()).abs().maxCoeff(), 5.0) << seed;
  }
}

// The residual the solver minimises is the one the evaluation reports.
TEST(AccelNorm, ResidualAndItsDerivativesMatchNumericDifferences) {
  const NormResidual r{Eigen::Vector3d(0.3, -0.9, 0.4), 1.0};
  double upper[6] = {1.01, 0.01, -0.02, 0.98, 0.005, 1.03};
  double b[3] = {0.01, -0.02, 0.03};
  using Jet = ceres::Jet<double, 9>;
  Jet ju[6], jb[3], out;
  for (int k = 0; k < 6; ++k) ju[k] = Jet(upper[k], k);
  for (int k = 0; k < 3; ++k) jb[k] = Jet(b[k], 6 + k);
  r(ju, jb, &out);
  for (int k = 0; k < 9; ++k) {
    double* p = k < 6 ? &upper[k] : &b[k - 6];
    const double h = 1e-6, saved = *p;
    double plus, minus;
    *p = saved + h;
    r(upper, b, &plus);
    *p = saved - h;
    r(upper, b, &minus);
    *p = saved;
    EXPECT_NEAR(out.v[k], (plus - minus) / (2 * h), 1e-8);
  }
  double value;
  r(upper, b, &value);
  Eigen::Matrix3d A;
  A << upper[0], upper[1], upper[2], 0, upper[3], upper[4], 0, 0, upper[5];
  EXPECT_NEAR(value, (A * (r.a - Eigen::Vector3d(b[0], b[1], b[2]))).norm() - 1.0, 1e-15);
}

TEST(AccelNorm, RefusesTooFewOrCoplanarPoses) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::multi_position;
  o.poses = 5;
  auto simulation = sim::simulate(o);
  const io::Recording rec = sim::to_recording(*simulation);
  CalibrateOptions co;
  co.method = Method::norm;
  auto run = calibrate(rec, Sensor::accelerometer, co);
  ASSERT_FALSE(run);
  EXPECT_NE(run.error().message.find("at least 9 still poses"), std::string::npos) << run.error().message;
  EXPECT_NE(run.error().message.find("found 5"), std::string::npos) << run.error().message;

  // Twelve poses all with gravity in the sensor's x-y plane.
  std::vector<StaticInterval> ring;
  Eigen::Matrix3Xd acc(3, 12 * 50);
  sim::Random rng(1);
  for (int k = 0; k < 12; ++k) {
    const double a = 2 * 3.14159265358979 * k / 12;
    StaticInterval iv;
    iv.begin = static_cast<std::size_t>(k * 50);
    iv.end = iv.begin + 50;
    for (int i = 0; i < 50; ++i)
      acc.col(k * 50 + i) = Eigen::Vector3d(std::cos(a), std::sin(a), 0) + rng.normal3(0.002);
    iv.mean[Sensor::accelerometer] = acc.middleCols(k * 50, 50).rowwise().mean();
    ring.push_back(iv);
  }
  auto planar = fit_accel_norm(acc, ring, {});
  ASSERT_FALSE(planar);
  EXPECT_NE(planar.error().message.find("do not span 3-D"), std::string::npos) << planar.error().message;
}

// An error the model lacks: each still pose carries its own offset of 3 mg (a mount that
// flexes, a pose not quite still, a little g-sensitivity), 1.5x the noise but shared by the
// pose's ~300 samples. Treating the samples as independent claimed errors several times too
// small; the delete-a-pose jackknife must cover the truth over 20 seeds, for b and for the
// six entries of A (compared in the fit's frame: the upper-triangular factor of A^T A).
TEST(AccelNorm, ErrorsCoverPoseErrorsTheModelLacks) {
  double z2 = 0;
  int count = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    auto simulation = sim::simulate(random_poses(seed));
    ASSERT_TRUE(simulation);
    sim::Random rng(seed + 500);
    Eigen::Matrix3Xd& acc = *simulation->readings[Sensor::accelerometer];
    for (const auto& [begin, end] : simulation->still) {
      const Eigen::Vector3d offset = rng.normal3(0.003);
      for (std::size_t i = begin; i < end; ++i) acc.col(static_cast<Eigen::Index>(i)) += offset;
    }
    const io::Recording rec = sim::to_recording(*simulation);
    CalibrateOptions co;
    co.method = Method::norm;
    auto run = calibrate(rec, Sensor::accelerometer, co);
    ASSERT_TRUE(run) << run.error().message;
    const Calibration& cal = run->calibration;
    ASSERT_TRUE(cal.A_std && cal.b_std);
    const Calibration& truth = *simulation->truth[Sensor::accelerometer];
    const Eigen::Matrix3d U = model::upper_cholesky(truth.A.transpose() * truth.A);
    for (int r = 0; r < 3; ++r) {
      z2 += std::pow((cal.b[r] - truth.b[r]) / (*cal.b_std)[r], 2);
      ++count;
      for (int c = r; c < 3; ++c) {
        z2 += std::pow((cal.A(r, c) - U(r, c)) / (*cal.A_std)(r, c), 2);
        ++count;
      }
    }
  }
  const double z = std::sqrt(z2 / count);
  RecordProperty("rms_z", std::to_string(z));
  EXPECT_GT(z, 0.6);
  EXPECT_LT(z, 1.6);
}

}  // namespace
}  // namespace triax
