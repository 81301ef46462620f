#include "triax/fit/mag_planar.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "test_helpers.hpp"
#include "triax/fit/imu_calibration.hpp"
#include "triax/fit/mag_calibrator.hpp"
#include "triax/sim/random.hpp"

namespace triax {
namespace {

// A magnetometer with soft and hard iron turned about the vertical only: `turns` times
// round (or through `arc` radians), the sensor mounted `tilt_deg` off level.
struct Turn {
  Eigen::Matrix3Xd raw;
  std::vector<double> yaw;
  Eigen::Matrix3d A;  // the truth: h_body = A (raw - b)
  Eigen::Vector3d b;
  Eigen::Vector3d up;      // the vertical in the sensor frame
  Eigen::Vector3d centre;  // the raw ellipse's centre: b + A^-1 (the field's vertical part)
};

Turn simulate_turn(std::uint64_t seed, double noise, double tilt_deg = 0, double arc = 6 * M_PI, int n = 3000) {
  sim::Random rng(seed);
  Turn t;
  t.A = Eigen::Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t.A(i, j) += rng.uniform(-0.1, 0.1);
  }
  for (int i = 0; i < 3; ++i) t.b[i] = rng.uniform(-30, 30);
  const double H = 48, dip = 62 * M_PI / 180;
  const Eigen::Vector3d world(H * std::cos(dip), 0, -H * std::sin(dip));  // z up
  const Eigen::Matrix3d mount =
      Eigen::AngleAxisd(tilt_deg * M_PI / 180, Eigen::Vector3d(1, 2, 0).normalized()).matrix();
  t.up = mount.transpose() * Eigen::Vector3d::UnitZ();
  t.centre = t.b + t.A.inverse() * (mount.transpose() * Eigen::Vector3d(0, 0, world.z()));
  t.raw.resize(3, n);
  for (int i = 0; i < n; ++i) {
    const double yaw = arc * i / n + rng.uniform(0, 0.01);
    t.yaw.push_back(yaw);
    const Eigen::Vector3d body = mount.transpose() * Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()) * world;
    t.raw.col(i) = t.A.inverse() * body + t.b + rng.normal3(noise);
  }
  return t;
}

// RMS of the heading errors about their mean: headings from (x_hat_0, x_hat_1) of `cal`, or
// for `ideal` from the truth's field in the true horizontal plane.
double heading_rms(const Turn& t, const Calibration* cal) {
  const Eigen::Vector3d e = (Eigen::Vector3d::UnitX() - t.up.x() * t.up).normalized(), f = t.up.cross(e);
  std::vector<double> err;
  double s = 0, c = 0;
  for (Eigen::Index i = 0; i < t.raw.cols(); ++i) {
    double heading;
    if (cal) {
      const Eigen::Vector3d h = cal->apply(t.raw.col(i));
      heading = std::atan2(h[1], h[0]);
    } else {
      const Eigen::Vector3d h = t.A * (t.raw.col(i) - t.b);
      heading = std::atan2(h.dot(f), h.dot(e));
    }
    // The field turns against the sensor: heading + yaw is constant.
    const double d = std::remainder(heading + t.yaw[static_cast<std::size_t>(i)], 2 * M_PI);
    err.push_back(d);
    s += std::sin(d);
    c += std::cos(d);
  }
  const double mean = std::atan2(s, c);
  double sum = 0;
  for (double d : err) sum += std::pow(std::remainder(d - mean, 2 * M_PI), 2);
  return std::sqrt(sum / static_cast<double>(err.size()));
}

// The headings are as good as the true calibration's: the fit's own error is small beside
// the noise of single samples (5 parameters against 3000 samples), level or tilted.
TEST(MagPlanar, HeadingsAsGoodAsTheTruth) {
  for (double tilt : {0.0, 5.0}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const Turn t = simulate_turn(seed, 0.3, tilt);
      auto fit = fit_planar(t.raw, {});
      ASSERT_TRUE(fit) << fit.error().message;
      const double ideal = heading_rms(t, nullptr), got = heading_rms(t, &fit->calibration);
      EXPECT_LT(got, 1.05 * ideal) << "seed " << seed << " tilt " << tilt;
      // The turn axis is the vertical (in the raw frame, up to the soft iron's tilt of it).
      EXPECT_GT(std::abs(fit->axis.dot((t.A.transpose() * t.up).normalized())), 1 - 1e-4);
      EXPECT_EQ(fit->covered_sectors, 36);
      EXPECT_TRUE(fit->missing.empty());
      EXPECT_GT(fit->heading_error_deg, 0.0);
      EXPECT_LT(fit->heading_error_deg, 0.2);
    }
  }
}

// The truth in the fit's own convention, for a level turn: b is the raw ellipse's centre
// (along the axis it includes the field's vertical part, which cannot be told from it);
// S is the upper-triangular map of the plane's coordinates (the fit's u, v) onto the circle
// of the fit's radius, A = [S [u v]^T ; sqrt(det S) n^T] with n the raw plane's normal.
Eigen::Matrix3d true_planar_A(const Turn& t, const PlanarFit& fit) {
  const Calibration& c = fit.calibration;
  // The fit's basis, read back from its A (its second row is S11 v^T).
  const Eigen::Vector3d n = fit.axis, v = c.A.row(1).transpose().normalized(), u = v.cross(n);
  Eigen::Matrix<double, 3, 2> U;
  U << u, v;
  const double horizontal = 48 * std::cos(62 * M_PI / 180);
  const Eigen::Matrix2d T = (t.A * U).topRows<2>() * (c.reference / horizontal);
  const Eigen::Matrix2d G = T.transpose() * T;
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  S(0, 0) = std::sqrt(G(0, 0));
  S(0, 1) = G(0, 1) / S(0, 0);
  S(1, 1) = std::sqrt(G(1, 1) - S(0, 1) * S(0, 1));
  const Eigen::Vector3d n_true = (t.A.transpose() * t.up).normalized();
  Eigen::Matrix3d A;
  A.topRows<2>() = S * U.transpose();
  A.row(2) = std::sqrt(S.determinant()) * (n_true.dot(n) < 0 ? -n_true : n_true).transpose();
  return A;
}

// Over 20 seeds the errors of b and A against that truth are as large as the reported
// standard errors say: white-noise errors alone, and with the jackknife over 20 time blocks
// (which on white noise must not inflate them beyond honesty).
TEST(MagPlanar, StandardErrorsAreHonest) {
  for (const bool jackknife : {false, true}) {
    double zb = 0, zA = 0;
    const int seeds = 20;
    for (std::uint64_t seed = 100; seed < 100 + static_cast<std::uint64_t>(seeds); ++seed) {
      const Turn t = simulate_turn(seed, 0.3);
      std::vector<int> block;
      if (jackknife) {
        for (Eigen::Index i = 0; i < t.raw.cols(); ++i) block.push_back(static_cast<int>(20 * i / t.raw.cols()));
      }
      auto fit = fit_planar(t.raw, {}, block);
      ASSERT_TRUE(fit) << fit.error().message;
      const Calibration& c = fit->calibration;
      ASSERT_TRUE(c.b_std && c.A_std);
      const Eigen::Matrix3d A = true_planar_A(t, *fit);
      for (int k = 0; k < 3; ++k) {
        zb += std::pow((c.b[k] - t.centre[k]) / (*c.b_std)[k], 2) / 3;
        for (int j = 0; j < 3; ++j) zA += std::pow((c.A(k, j) - A(k, j)) / (*c.A_std)(k, j), 2) / 9;
      }
    }
    for (const auto& [name, z] : {std::pair{"b", zb}, {"A", zA}}) {
      const double rms = std::sqrt(z / seeds);
      EXPECT_GT(rms, 0.7) << name << (jackknife ? " with the jackknife" : "");
      EXPECT_LT(rms, 1.5) << name << (jackknife ? " with the jackknife" : "");
    }
  }
}

// 2 % wild samples (spikes of 20-60 uT): the robust loss keeps the centre within 1.5x of
// the clean fit's error, averaged over seeds.
TEST(MagPlanar, WildSamplesDoNotMoveTheCentre) {
  double clean = 0, wild = 0;
  for (std::uint64_t seed = 40; seed < 50; ++seed) {
    Turn t = simulate_turn(seed, 0.3);
    auto a = fit_planar(t.raw, {});
    sim::Random rng(seed);
    for (Eigen::Index i = 0; i < t.raw.cols(); i += 50) t.raw.col(i) += rng.uniform(20, 60) * rng.unit_vector();
    auto b = fit_planar(t.raw, {});
    ASSERT_TRUE(a && b);
    clean += (a->calibration.b - t.centre).head<2>().norm();
    wild += (b->calibration.b - t.centre).head<2>().norm();
    // Screened or down-weighted (a small spike along the axis need be neither).
    EXPECT_GT(b->screened + b->downweighted, a->screened + a->downweighted + 30);
  }
  EXPECT_LT(wild, 1.5 * clean);
}

TEST(MagPlanar, ShortArcIsRefusedWithTheMissingHeadings) {
  const Turn t = simulate_turn(3, 0.3, 0, M_PI / 3);
  auto fit = fit_planar(t.raw, {});
  ASSERT_FALSE(fit);
  EXPECT_NE(fit.error().message.find("turn it all the way round"), std::string::npos) << fit.error().message;
  EXPECT_NE(fit.error().message.find("none at heading"), std::string::npos) << fit.error().message;
}

// Through the streaming calibrator: auto refuses the turn and points to planar, which
// calibrates it; a given field is refused (planar estimates the horizontal one).
TEST(MagPlanar, ThroughTheCalibrator) {
  const Turn t = simulate_turn(4, 0.3);
  MagCalibrator automatic;
  automatic.add(t.raw);
  auto refused = automatic.finish();
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, ErrorCode::not_determined);
  EXPECT_TRUE(test::mentions(refused.error(), "MagCalibratorOptions::planar", "true")) << refused.error().message;

  MagCalibratorOptions o;
  o.planar = true;
  MagCalibrator planar(o);
  planar.add(t.raw);
  auto cal = planar.finish();
  ASSERT_TRUE(cal) << cal.error().message;
  EXPECT_EQ(cal->method, "planar");
  ASSERT_TRUE(cal->magnetometer_quality);
  EXPECT_EQ(cal->magnetometer_quality->model, MagModel::planar);
  EXPECT_EQ(cal->magnetometer_quality->covered_cells, 36);
  EXPECT_TRUE(cal->warnings.empty()) << cal->warnings.front();
  EXPECT_LT(heading_rms(t, &*cal), 1.05 * heading_rms(t, nullptr));

  // Rocking through the turn by a few degrees (the field's vertical part swinging by up to
  // 3 uT): calibrated, with a warning; by 20 degrees (15 uT), refused.
  for (const double swing : {3.0, 15.0}) {
    Eigen::Matrix3Xd wobbly = t.raw;
    for (Eigen::Index i = 0; i < wobbly.cols(); ++i) {
      wobbly.col(i) += swing * std::sin(0.05 * static_cast<double>(i)) * t.A.inverse().col(2);
    }
    MagCalibrator tilting(o);
    tilting.add(wobbly);
    auto rocked = tilting.finish();
    if (swing < 10) {
      ASSERT_TRUE(rocked) << rocked.error().message;
      ASSERT_FALSE(rocked->warnings.empty());
      EXPECT_NE(rocked->warnings.front().find("not level"), std::string::npos) << rocked->warnings.front();
    } else {
      ASSERT_FALSE(rocked);
      EXPECT_NE(rocked.error().message.find("not a turn about one axis"), std::string::npos) << rocked.error().message;
    }
  }
  // Turned every way (a full sphere of directions): refused, not fitted as a plane.
  sim::Random rng(9);
  Eigen::Matrix3Xd sphere(3, 3000);
  for (Eigen::Index i = 0; i < sphere.cols(); ++i) sphere.col(i) = 48 * rng.unit_vector() + Eigen::Vector3d(5, 6, 7);
  MagCalibrator everyway(o);
  everyway.add(sphere);
  auto not_planar = everyway.finish();
  ASSERT_FALSE(not_planar);
  EXPECT_NE(not_planar.error().message.find("not a turn about one axis"), std::string::npos)
      << not_planar.error().message;

  o.fit.reference = 48;
  MagCalibrator given(o);
  given.add(t.raw);
  auto with_field = given.finish();
  ASSERT_FALSE(with_field);
  EXPECT_TRUE(test::mentions(with_field.error(), "MagCalibratorOptions::fit.reference")) << with_field.error().message;
}

TEST(MagPlanar, NotForTheImu) {
  ImuOptions o;
  o.magnetometer.planar = true;
  io::Recording rec;
  rec.sensors[Sensor::accelerometer] = Eigen::Matrix3Xd::Zero(3, 10);
  rec.sensors[Sensor::gyroscope] = Eigen::Matrix3Xd::Zero(3, 10);
  auto cal = calibrate_imu(rec, o);
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("planar"), std::string::npos) << cal.error().message;
}

}  // namespace
}  // namespace triax
