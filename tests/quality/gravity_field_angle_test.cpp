#include "triax/quality/gravity_field_angle.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "triax/sim/random.hpp"

namespace triax {
namespace {

constexpr double kDeg = M_PI / 180;

// `n` still samples: gravity of norm 1 in random directions, and a field of norm 48 at the
// angle angles[i] (degrees) from it, about a random axis. Exact to a few ulps.
struct Samples2 {
  Eigen::Matrix3Xd acc, mag;
};
Samples2 at_angles(const std::vector<double>& angles, std::uint64_t seed) {
  sim::Random rng(seed);
  const auto n = static_cast<Eigen::Index>(angles.size());
  Samples2 s{Eigen::Matrix3Xd(3, n), Eigen::Matrix3Xd(3, n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d g = rng.unit_vector();
    const Eigen::Vector3d axis = g.cross(rng.unit_vector()).normalized();
    s.acc.col(i) = g;
    s.mag.col(i) = 48 * (Eigen::AngleAxisd(angles[static_cast<std::size_t>(i)] * kDeg, axis) * g);
  }
  return s;
}

Calibration identity() {
  Calibration c;
  c.A = Eigen::Matrix3d::Identity();
  c.b = Eigen::Vector3d::Zero();
  return c;
}

// The spread of angles far smaller than their mean keeps its digits: 150 deg +- 1e-5 deg
// (sum2 / n - mean^2 of the angles themselves leaves 4 of 16 digits here, and gave 7e-11
// relative on a tumble of 10^6 samples with a spread of 2.6 deg).
TEST(GravityFieldAngle, SmallSpreadAboutALargeMeanKeepsItsDigits) {
  sim::Random rng(7);
  std::vector<double> angles(20000);
  for (double& a : angles) a = 150 + 1e-5 * rng.normal();
  double mean = 0;
  for (double a : angles) mean += a / static_cast<double>(angles.size());
  double var = 0;
  for (double a : angles) var += (a - mean) * (a - mean) / static_cast<double>(angles.size());
  const Samples2 s = at_angles(angles, 3);
  const auto angle = gravity_field_angle(s.acc, s.mag, identity());
  ASSERT_TRUE(angle) << angle.error().message;
  EXPECT_EQ(angle->samples, angles.size());
  // Each angle is exact to about 1e-14 deg (acos near 150 deg): 1e-9 of the spread.
  EXPECT_NEAR(angle->mean_deg, mean, 1e-12);
  EXPECT_NEAR(angle->spread_deg, std::sqrt(var), 1e-6 * std::sqrt(var));
}

// Several calibrations at once (the first on another core) give what each gives alone.
TEST(GravityFieldAngle, SeveralCalibrationsEqualEachAlone) {
  sim::Random rng(11);
  std::vector<double> angles(30000);
  for (double& a : angles) a = 120 + 2 * rng.normal();
  const Samples2 s = at_angles(angles, 5);
  Calibration shifted = identity();
  shifted.b = Eigen::Vector3d(0.5, -0.2, 0.1);
  shifted.A(0, 1) = 0.02;
  const Calibration plain = identity();
  const auto both = gravity_field_angles(s.acc, s.mag, {&shifted, &plain});
  ASSERT_TRUE(both) << both.error().message;
  ASSERT_EQ(both->size(), 2u);
  const auto one = gravity_field_angle(s.acc, s.mag, shifted);
  const auto two = gravity_field_angle(s.acc, s.mag, identity());
  ASSERT_TRUE(one && two);
  EXPECT_EQ((*both)[0].mean_deg, one->mean_deg);
  EXPECT_EQ((*both)[0].spread_deg, one->spread_deg);
  EXPECT_EQ((*both)[1].mean_deg, two->mean_deg);
  EXPECT_EQ((*both)[1].spread_deg, two->spread_deg);
  // 2 deg: a standard deviation of n samples errs by 2 / sqrt(2 n) = 0.008 deg; 4 of those.
  EXPECT_NEAR(two->spread_deg, 2, 4 * 2 / std::sqrt(2 * 30000.0));
}

// The still samples found first (as the CLI does while the fit runs) give the same bits as
// finding them with the angles; with a calibrated accelerometer, its calibration applied.
TEST(GravityFieldAngle, StillSamplesFoundFirstGiveTheSameAngles) {
  sim::Random rng(13);
  std::vector<double> angles(12000);
  for (double& a : angles) a = 135 + rng.normal();
  Samples2 s = at_angles(angles, 9);
  // A tenth of the samples in motion (3 % more acceleration): not still.
  for (Eigen::Index i = 0; i < s.acc.cols(); i += 10) s.acc.col(i) *= 1.03;
  Calibration accel = identity();
  accel.A(1, 1) = 1.001;
  accel.b = Eigen::Vector3d(0.001, 0, -0.002);
  const Calibration mag = identity();
  const auto still = find_still_samples(s.acc, &accel);
  ASSERT_TRUE(still) << still.error().message;
  EXPECT_EQ(still->index.size(), still->gravity_norm.size());
  EXPECT_NEAR(static_cast<double>(still->index.size()), 0.9 * 12000, 1);
  const auto first = gravity_field_angles(s.acc, s.mag, *still, {&mag});
  const auto at_once = gravity_field_angles(s.acc, s.mag, {&mag}, &accel);
  ASSERT_TRUE(first && at_once);
  EXPECT_EQ((*first)[0].samples, (*at_once)[0].samples);
  EXPECT_EQ((*first)[0].mean_deg, (*at_once)[0].mean_deg);
  EXPECT_EQ((*first)[0].spread_deg, (*at_once)[0].spread_deg);
}

// The still samples are those within the tolerance of the median norm as nth_element over a
// copy of the norms finds it (the search's median takes another way, copying nothing): for
// odd and even counts, with norms of many ties (quantized, as a 16-bit sensor's are), with
// a wide spread (a drop: 0 g, and a knock: 8 g) and with every norm the same.
TEST(GravityFieldAngle, StillSamplesAreWithinTheToleranceOfTheMedianNorm) {
  for (const Eigen::Index n :
       {Eigen::Index{1}, Eigen::Index{2}, Eigen::Index{1001}, Eigen::Index{250000}, Eigen::Index{250001}}) {
    for (int kind = 0; kind < 4; ++kind) {
      sim::Random rng(static_cast<std::uint64_t>(n) * 7 + static_cast<std::uint64_t>(kind));
      Eigen::Matrix3Xd acc(3, n);
      for (Eigen::Index i = 0; i < n; ++i) {
        const double norm = kind == 0   ? 1 + 0.03 * rng.normal()
                            : kind == 1 ? std::round((1 + 0.03 * rng.normal()) * 2048) / 2048
                            : kind == 2 ? (i % 97 == 0   ? 0.0
                                           : i % 89 == 0 ? 8.0
                                                         : 1 + 0.03 * rng.normal())
                                        : 1.0;
        acc.col(i) = norm * Eigen::Vector3d::UnitZ();
      }
      std::vector<double> norms(static_cast<std::size_t>(n));
      for (Eigen::Index i = 0; i < n; ++i) norms[static_cast<std::size_t>(i)] = acc.col(i).norm();
      std::vector<double> sorted = norms;
      std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
      const double median = sorted[sorted.size() / 2];
      std::vector<Eigen::Index> expected;
      for (std::size_t i = 0; i < norms.size(); ++i) {
        if (std::abs(norms[i] - median) <= 0.02 * median) expected.push_back(static_cast<Eigen::Index>(i));
      }
      const auto still = find_still_samples(acc);
      ASSERT_TRUE(still) << still.error().message;
      EXPECT_EQ(still->index, expected) << n << " samples, kind " << kind;
      ASSERT_EQ(still->gravity_norm.size(), expected.size());
      for (std::size_t k = 0; k < expected.size(); ++k) {
        ASSERT_EQ(still->gravity_norm[k], norms[static_cast<std::size_t>(expected[k])]);
      }
    }
  }
}

TEST(GravityFieldAngle, RefusesTooFewStillSamples) {
  const Samples2 s = at_angles(std::vector<double>(99, 100.0), 1);
  const auto angle = gravity_field_angle(s.acc, s.mag, identity());
  ASSERT_FALSE(angle);
  EXPECT_NE(angle.error().message.find("only 99 still samples"), std::string::npos) << angle.error().message;
}

}  // namespace
}  // namespace triax
