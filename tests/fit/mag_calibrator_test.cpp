#include "triax/fit/mag_calibrator.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "test_helpers.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/fit/ellipsoid_li.hpp"
#include "triax/model/ellipsoid.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

struct MagData {
  Eigen::Matrix3Xd x;
  Calibration truth;
};

MagData simulate_mag(sim::SimulationOptions o) {
  o.sensors[Sensor::accelerometer] = o.sensors[Sensor::gyroscope] = false;
  auto s = sim::simulate(o);
  EXPECT_TRUE(s) << s.error().message;
  return {*s->readings[Sensor::magnetometer], *s->truth[Sensor::magnetometer]};
}

// The six still poses of the paper joined by the shortest turns (one yaw for all).
sim::SimulationOptions six_pose(std::uint64_t seed) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::six_position;
  o.random_yaw = false;
  o.seed = seed;
  return o;
}

sim::SimulationOptions hemisphere_tumble(std::uint64_t seed) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::tumble;
  o.duration_s = 60;
  o.seed = seed;
  return o;
}

// The samples whose true field direction has z > 0.
MagData upper_half(const MagData& d) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < d.x.cols(); ++i) {
    if (d.truth.apply(d.x.col(i)).z() > 0) keep.push_back(i);
  }
  MagData out{Eigen::Matrix3Xd(3, static_cast<Eigen::Index>(keep.size())), d.truth};
  for (std::size_t k = 0; k < keep.size(); ++k) out.x.col(static_cast<Eigen::Index>(k)) = d.x.col(keep[k]);
  return out;
}

Calibration calibrate(const Eigen::Matrix3Xd& x, MagCalibratorOptions o, std::size_t block = 0) {
  MagCalibrator c(o);
  if (block == 0) {
    c.add(x);
  } else {
    for (Eigen::Index i = 0; i < x.cols(); i += static_cast<Eigen::Index>(block)) {
      c.add(x.middleCols(i, std::min<Eigen::Index>(static_cast<Eigen::Index>(block), x.cols() - i)));
    }
  }
  auto cal = c.finish();
  EXPECT_TRUE(cal) << cal.error().message;
  return cal ? *cal : Calibration{};
}

MagCalibratorOptions with_field(double H) {
  MagCalibratorOptions o;
  o.fit.reference = H;
  o.per_cell = 100000;  // no thinning: the bound below is for every sample
  return o;
}

// Cramer-Rao bound of b for these samples: the inverse Fisher information of the
// geometric residual at the truth (full model), per-axis raw noise sigma. The residual's
// sensitivity to the raw noise, |dr/dh|, scales each sample's variance.
Eigen::Vector3d centre_bound(const Eigen::Matrix3Xd& x, const Calibration& truth, double sigma) {
  using Jet = ceres::Jet<double, 12>;
  const Eigen::Matrix3d U = model::upper_cholesky(truth.A.transpose() * truth.A);
  const double p[9] = {U(0, 0), U(0, 1), U(0, 2), U(1, 1), U(1, 2), U(2, 2), truth.b[0], truth.b[1], truth.b[2]};
  Eigen::Matrix<double, 9, 9> fisher = Eigen::Matrix<double, 9, 9>::Zero();
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    Jet upper[6], centre[3], r;
    for (int k = 0; k < 6; ++k) upper[k] = Jet(p[k], k);
    for (int k = 0; k < 3; ++k) centre[k] = Jet(p[6 + k], 6 + k);
    // The residual at h + n: its derivative in n (slots 9-11) is shifting h against b.
    Eigen::Vector3d h = x.col(i);
    GeometricResidual{h, truth.reference}(upper, centre, &r);
    const Eigen::Matrix<double, 9, 1> g = r.v.head<9>();
    const double sensitivity2 = r.v.segment<3>(6).squaredNorm();  // |dr/dh| = |dr/db|
    fisher += g * g.transpose() / (sigma * sigma * sensitivity2);
  }
  return fisher.inverse().diagonal().tail<3>().cwiseSqrt();
}

// Streaming in blocks of any size gives the same fit as one call: the thinning is a
// pure function of the samples and their order.
TEST(MagCalibrator, BlocksDoNotChangeTheResult) {
  auto o = hemisphere_tumble(5);
  o.duration_s = 300;
  const MagData d = simulate_mag(o);
  MagCalibratorOptions mo;
  mo.per_cell = 40;
  const Calibration whole = calibrate(d.x, mo);
  for (std::size_t block : {1u, 777u, 65536u}) {
    const Calibration parts = calibrate(d.x, mo, block);
    EXPECT_EQ((parts.A - whole.A).cwiseAbs().maxCoeff(), 0.0) << block;
    EXPECT_EQ((parts.b - whole.b).cwiseAbs().maxCoeff(), 0.0) << block;
  }
  ASSERT_TRUE(whole.magnetometer_quality);
  EXPECT_LE(whole.magnetometer_quality->samples_fitted, 80u * 40u);
  // A fit at any moment, with its uncertainty, leaves the stream as it was.
  MagCalibrator c(mo);
  c.add(d.x.leftCols(d.x.cols() / 2));
  auto midway = c.finish();
  ASSERT_TRUE(midway) << midway.error().message;
  ASSERT_TRUE(midway->b_std && midway->magnetometer_quality);
  EXPECT_EQ(midway->magnetometer_quality->samples_seen, static_cast<std::size_t>(d.x.cols() / 2));
  c.add(d.x.rightCols(d.x.cols() - d.x.cols() / 2));
  auto end = c.finish();
  ASSERT_TRUE(end);
  EXPECT_EQ((end->b - whole.b).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(whole.magnetometer_quality->samples_seen, static_cast<std::size_t>(d.x.cols()));
}

// Options out of range are refused by name, never repaired (per_cell 0 once became 1).
TEST(MagCalibrator, OptionsOutOfRangeAreRefusedNotRepaired) {
  const MagData d = simulate_mag(hemisphere_tumble(2));
  const auto refusal = [&](MagCalibratorOptions o) {
    MagCalibrator c(o);
    c.add(d.x);
    EXPECT_EQ(c.kept(), 0u);
    auto cal = c.finish();
    EXPECT_FALSE(cal);
    EXPECT_FALSE(c.running_fit());
    return cal ? std::string() : cal.error().message;
  };
  MagCalibratorOptions o;
  o.per_cell = 0;
  EXPECT_EQ(refusal(o), "0 samples per direction cell: expected >= 1");
  o = {};
  o.fit.reference = std::nan("");
  EXPECT_NE(refusal(o).find("the reference magnitude nan (gravity or field): expected a finite number > 0"),
            std::string::npos);
  o = {};
  o.loss_scale = -1;
  EXPECT_EQ(refusal(o), "loss scale -1: expected a finite number >= 0 (0: from the noise)");
  o = {};
  o.model_test_level = 0;
  EXPECT_EQ(refusal(o), "model test level 0: expected a probability in (0, 1)");
  o = {};
  o.model = MagModel::planar;
  EXPECT_EQ(refusal(o), "model planar is asked for with `planar`, not `model`");
}

TEST(MagCalibrator, MemoryIsBoundedByTheCells) {
  sim::Random rng(9);
  MagCalibratorOptions mo;
  mo.per_cell = 50;
  MagCalibrator c(mo);
  const Eigen::Matrix3d A_inv = Eigen::Vector3d(1.1, 0.9, 1.0).asDiagonal();
  for (int block = 0; block < 20; ++block) {
    c.add(test::ellipsoid_points(rng, 50000, A_inv, Eigen::Vector3d(10, -20, 5), 48, 0.3));
    EXPECT_LE(c.kept(), 80u * 50u);
  }
  EXPECT_EQ(c.seen(), 1000000u);
  EXPECT_EQ(c.covered_cells(), 80);
}

// Partial coverage, where li is biased: over 20 seeds the geometric fit's centre error
// must be within 1.2x of the Cramer-Rao bound for the same samples, well under li's
// (0.6x or better), and explained by its standard errors (RMS of error / SE in 0.7-1.5).
struct PartialCoverageFigures {
  double ml = 0, li = 0, bound = 0, z = 0;
};

template <class MakeData>
PartialCoverageFigures partial_coverage(MakeData make, double noise = sim::SimulationOptions{}.mag_noise,
                                        int seeds = 20) {
  double ml = 0, li = 0, bound = 0, z2 = 0;
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(seeds); ++seed) {
    const MagData d = make(seed);
    MagCalibratorOptions mo = with_field(d.truth.reference);
    mo.model = MagModel::full;
    const Calibration cal = calibrate(d.x, mo);
    EXPECT_TRUE(cal.b_std);
    if (!cal.b_std) return {};
    FitOptions fo;
    fo.reference = d.truth.reference;
    auto algebraic = fit_li(Sensor::magnetometer, d.x, fo);
    EXPECT_TRUE(algebraic);
    if (!algebraic) return {};
    ml += (cal.b - d.truth.b).squaredNorm();
    li += (algebraic->b - d.truth.b).squaredNorm();
    bound += centre_bound(d.x, d.truth, noise).squaredNorm();
    z2 += (cal.b - d.truth.b).cwiseQuotient(*cal.b_std).squaredNorm() / 3;
  }
  return {std::sqrt(ml / seeds), std::sqrt(li / seeds), std::sqrt(bound / seeds), std::sqrt(z2 / seeds)};
}

void expect_trustworthy(const PartialCoverageFigures& f) {
  EXPECT_LT(f.ml, 1.2 * f.bound) << "ml " << f.ml << " bound " << f.bound;
  EXPECT_LT(f.ml, 0.6 * f.li) << "ml " << f.ml << " li " << f.li;
  EXPECT_GT(f.z, 0.7);
  EXPECT_LT(f.z, 1.5);
}

// li's bias grows as sigma^2 while the noise-limited error shrinks as sigma / sqrt(N):
// measured over these 20 seeds, ml / li is 0.97 at 0.2 uT, 0.67 at 0.5, 0.43 at 1 uT (a
// hand-held consumer magnetometer near electronics) and 0.32 at 2 uT.
TEST(MagCalibrator, SixPosesWithShortTurns) {
  const double noise = 1.0;
  const auto f = partial_coverage(
      [&](std::uint64_t seed) {
        auto o = six_pose(seed);
        o.mag_noise = noise;
        return simulate_mag(o);
      },
      noise);
  expect_trustworthy(f);
}

// At low noise li is hardly biased; the geometric fit must then be no worse.
TEST(MagCalibrator, SixPosesAtLowNoiseNoWorseThanLi) {
  const auto f = partial_coverage([](std::uint64_t seed) { return simulate_mag(six_pose(seed)); });
  EXPECT_LT(f.ml, 1.2 * f.bound) << "ml " << f.ml << " bound " << f.bound;
  EXPECT_LE(f.ml, f.li) << "ml " << f.ml << " li " << f.li;
}

// Full coverage: at the bound and no worse than li, which is nearly efficient there. The
// two errors differ by a few percent either way over 20 seeds (li was 4 % better on seeds
// 1-20), so 100 seeds: measured ml / li = 0.999.
TEST(MagCalibrator, FullSphereNoWorseThanLi) {
  const auto f = partial_coverage([](std::uint64_t seed) { return simulate_mag(hemisphere_tumble(seed)); },
                                  sim::SimulationOptions{}.mag_noise, 100);
  EXPECT_LT(f.ml, 1.2 * f.bound) << "ml " << f.ml << " bound " << f.bound;
  EXPECT_LE(f.ml, 1.01 * f.li) << "ml " << f.ml << " li " << f.li;
  EXPECT_GT(f.z, 0.7);
  EXPECT_LT(f.z, 1.5);
}

TEST(MagCalibrator, Hemisphere) {
  const auto f = partial_coverage([](std::uint64_t seed) { return upper_half(simulate_mag(hemisphere_tumble(seed))); });
  expect_trustworthy(f);
}

// An error the model lacks: a slow disturbance (iron the hand passes, a field not uniform
// over the path) of 5x the noise, a few sines of 3-15 s per axis with random phases. The
// white-noise errors miss it; the honest ones (the jackknife over time blocks) must cover
// the truth over 20 seeds, as they must on white noise alone (the tests above).
TEST(MagCalibrator, ErrorsCoverAnErrorTheModelLacks) {
  double z2 = 0, z2_white = 0;
  const int seeds = 20;
  for (std::uint64_t seed = 1; seed <= static_cast<std::uint64_t>(seeds); ++seed) {
    MagData d = simulate_mag(hemisphere_tumble(seed));
    sim::Random rng(seed + 1000);
    const double rate = sim::SimulationOptions{}.rate_hz;
    for (int axis = 0; axis < 3; ++axis) {
      for (int j = 0; j < 3; ++j) {
        const double period = rng.uniform(3.0, 15.0), phase = rng.uniform(0.0, 2 * M_PI);
        for (Eigen::Index i = 0; i < d.x.cols(); ++i) {
          d.x(axis, i) += 1.0 / std::sqrt(1.5) * std::sin(2 * M_PI * static_cast<double>(i) / rate / period + phase);
        }
      }
    }
    MagCalibratorOptions mo;
    mo.fit.reference = d.truth.reference;
    mo.model = MagModel::full;
    const Calibration cal = calibrate(d.x, mo);
    ASSERT_TRUE(cal.b_std && cal.magnetometer_quality && cal.magnetometer_quality->b_std_white);
    z2 += (cal.b - d.truth.b).cwiseQuotient(*cal.b_std).squaredNorm() / 3;
    z2_white += (cal.b - d.truth.b).cwiseQuotient(*cal.magnetometer_quality->b_std_white).squaredNorm() / 3;
    EXPECT_GT(cal.magnetometer_quality->uncertainty_ratio, 1.5) << cal.magnetometer_quality->uncertainty_reason;
    EXPECT_GT(cal.magnetometer_quality->model_error_ratio, 2.0) << cal.magnetometer_quality->uncertainty_reason;
  }
  const double z = std::sqrt(z2 / seeds), z_white = std::sqrt(z2_white / seeds);
  RecordProperty("rms_z", std::to_string(z));
  RecordProperty("rms_z_white", std::to_string(z_white));
  EXPECT_GT(z, 0.6) << "white " << z_white;
  EXPECT_LT(z, 1.6) << "white " << z_white;
  EXPECT_GT(z_white, 2.0) << "the disturbance is too small to test anything";
}

// 2 % wild samples, as spikes in random directions and as a motor's steady pull over a
// stretch of the recording: with the defaults (screening, Huber loss) the centre stays
// within 1.5x of the clean error (RMS over 10 seeds), and the bad samples are counted.
TEST(MagCalibrator, TwoPercentOutliersKeepTheCleanAccuracy) {
  for (const bool motor : {false, true}) {
    double clean = 0, dirty = 0;
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      sim::Random rng(seed);
      const Eigen::Matrix3d A_inv = Eigen::Vector3d(1.08, 0.95, 1.0).asDiagonal();
      const Eigen::Vector3d b(20, -35, 12);
      Eigen::Matrix3Xd x = test::ellipsoid_points(rng, 3000, A_inv, b, 48, 0.3);
      MagCalibratorOptions mo;
      mo.fit.reference = 48;
      clean += (calibrate(x, mo).b - b).squaredNorm();
      if (motor) {
        x.middleCols(1000, 60).colwise() += Eigen::Vector3d(15, -10, 5);
      } else {
        for (int i = 0; i < 60; ++i) x.col(i * 50) += rng.normal3(40.0);
      }
      const Calibration cal = calibrate(x, mo);
      dirty += (cal.b - b).squaredNorm();
      ASSERT_TRUE(cal.magnetometer_quality);
      EXPECT_GE(cal.magnetometer_quality->downweighted + cal.magnetometer_quality->screened, 50u);
    }
    EXPECT_LT(std::sqrt(dirty), 1.5 * std::sqrt(clean))
        << (motor ? "motor" : "spikes") << ": dirty " << std::sqrt(dirty) << " clean " << std::sqrt(clean);
  }
}

// Raw counts (400 per uT): the loss scale and the screening work in the data's own units.
TEST(MagCalibrator, RawCountsWithOutliers) {
  sim::Random rng(21);
  const double counts = 400;
  const Eigen::Matrix3d A_inv = counts * Eigen::Vector3d(1.05, 0.97, 1.0).asDiagonal();
  const Eigen::Vector3d b(1200, -3400, 550);
  Eigen::Matrix3Xd x = test::ellipsoid_points(rng, 4000, A_inv, b, 48, 0.3 * counts);
  for (int i = 0; i < 80; ++i) x.col(i * 50) += rng.normal3(40.0 * counts);
  MagCalibratorOptions mo;
  mo.fit.reference = 48;
  const Calibration cal = calibrate(x, mo);
  ASSERT_TRUE(cal.magnetometer_quality);
  // Centre within 6 standard errors of the clean bound sqrt(3 sigma^2 / N) per axis.
  EXPECT_LT((cal.b - b).cwiseAbs().maxCoeff(), 6 * std::sqrt(3.0 / 4000) * 0.3 * counts);
  EXPECT_NEAR(cal.magnetometer_quality->residual_sigma, 0.3 * counts, 0.05 * 0.3 * counts);
  EXPECT_NEAR(cal.magnetometer_quality->loss_scale, 3 * 0.3 * counts, 0.5 * 0.3 * counts);
}

// auto picks the simplest model that the data supports.
TEST(MagCalibrator, AutoPicksTheTrueModel) {
  Eigen::Matrix3d full;
  full << 1.05, 0.06, -0.03, 0.02, 0.95, 0.05, -0.04, 0.03, 1.0;
  const std::pair<const char*, Eigen::Matrix3d> cases[] = {
      {"hard", Eigen::Matrix3d::Identity()},
      {"diagonal", Eigen::Vector3d(1.06, 0.96, 1.0).asDiagonal()},
      {"full", full},
  };
  for (const auto& [name, A_inv] : cases) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      sim::Random rng(seed);
      const Eigen::Matrix3Xd x = test::ellipsoid_points(rng, 3000, A_inv, Eigen::Vector3d(5, 10, -15), 48, 0.3);
      MagCalibratorOptions mo;
      mo.fit.reference = 48;
      const Calibration cal = calibrate(x, mo);
      ASSERT_TRUE(cal.magnetometer_quality);
      EXPECT_EQ(to_string(cal.magnetometer_quality->model), name)
          << "seed " << seed << ": " << cal.magnetometer_quality->model_reason;
    }
  }
}

// A turn about the vertical only (a table): the samples lie on a circle, which does
// not determine a full model. Refused, saying why and what is missing.
TEST(MagCalibrator, YawOnlyIsRefused) {
  sim::Random rng(2);
  const double H = 48, dip = 62 * M_PI / 180;
  Eigen::Matrix3Xd x(3, 3000);
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    const double yaw = 2 * M_PI * static_cast<double>(i) / 500;
    x.col(i) = H * Eigen::Vector3d(std::cos(dip) * std::cos(yaw), std::cos(dip) * std::sin(yaw), -std::sin(dip)) +
               Eigen::Vector3d(10, 20, 30) + rng.normal3(0.3);
  }
  for (auto model :
       {std::optional<MagModel>(), std::optional<MagModel>(MagModel::full), std::optional<MagModel>(MagModel::hard)}) {
    MagCalibratorOptions mo;
    mo.model = model;
    MagCalibrator c(mo);
    c.add(x);
    auto cal = c.finish();
    ASSERT_FALSE(cal) << "model " << (model ? to_string(*model) : "auto");
    EXPECT_NE(cal.error().message.find("cover"), std::string::npos) << cal.error().message;
    // The turn was about z: the directions never reached were around +z and -z.
    EXPECT_NE(cal.error().message.find("none around +z"), std::string::npos) << cal.error().message;
    EXPECT_NE(cal.error().message.find("around -z"), std::string::npos) << cal.error().message;
  }
}

// A sensor that stood still: its noise about one point fits a "sphere" of the noise's size
// (|x_hat| spreading 40 %), which must be refused, not returned (the peers' static benchmark
// log gave an offset 580x the "field" with a warning only). A field disturbed throughout
// (samples along a random walk far larger than the noise, off any ellipsoid) is refused too.
TEST(MagCalibrator, NoEllipsoidIsRefused) {
  sim::Random rng(9);
  Eigen::Matrix3Xd still(3, 20000);
  for (Eigen::Index i = 0; i < still.cols(); ++i) still.col(i) = Eigen::Vector3d(22, 3, -41) + rng.normal3(0.05);
  MagCalibrator c{MagCalibratorOptions{}};
  c.add(still);
  auto cal = c.finish();
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("do not lie on an ellipsoid"), std::string::npos) << cal.error().message;
  EXPECT_NE(cal.error().message.find("was not turned"), std::string::npos) << cal.error().message;
  // And by the paper's methods too: li (which fits the noise as readily) with the same
  // reason, merayo and frosio already by their own (no ellipsoid, no convergence).
  auto li = calibrate_magnetometer(still, Method::li, FitOptions{});
  ASSERT_FALSE(li);
  EXPECT_NE(li.error().message.find("was not turned"), std::string::npos) << li.error().message;
  for (Method method : {Method::merayo, Method::frosio}) {
    EXPECT_FALSE(calibrate_magnetometer(still, method, FitOptions{})) << to_string(method);
  }

  Eigen::Matrix3Xd wander(3, 20000);
  Eigen::Vector3d h(30, 0, 0);
  for (Eigen::Index i = 0; i < wander.cols(); ++i) {
    h += rng.normal3(0.5);
    wander.col(i) = h + rng.normal3(0.05);
  }
  MagCalibrator d{MagCalibratorOptions{}};
  d.add(wander);
  auto disturbed = d.finish();
  ASSERT_FALSE(disturbed);
  EXPECT_NE(disturbed.error().message.find("disturbed throughout"), std::string::npos) << disturbed.error().message;
}

// Beyond the sanity bounds: kept with a warning naming the figure and the limit by default,
// refused with the strict bounds, unchecked with the bounds off.
TEST(MagCalibrator, SanityBounds) {
  sim::Random rng(5);
  struct Case {
    Eigen::Matrix3d A_inv;
    Eigen::Vector3d b;
    double field;
    const char* reason;
  };
  const Case cases[] = {
      {Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 2, 3), 300, "outside 15..95"},
      {Eigen::Matrix3d::Identity(), Eigen::Vector3d(200, 0, 0), 48, "the limit is 3.6x"},
      {Eigen::Vector3d(3.0, 1.0, 1.0).asDiagonal(), Eigen::Vector3d(1, 2, 3), 30, "the limit is 2.25x"},
  };
  for (const Case& c : cases) {
    const Eigen::Matrix3Xd x = test::ellipsoid_points(rng, 3000, c.A_inv, c.b, c.field, 0.3);
    MagCalibratorOptions mo;
    mo.fit.unit = "uT";
    mo.bounds = default_mag_bounds("uT");
    auto warned = MagCalibrator(mo);
    warned.add(x);
    auto kept = warned.finish();
    ASSERT_TRUE(kept) << c.reason << ": " << kept.error().message;
    ASSERT_EQ(kept->warnings.size(), 1u) << c.reason;
    EXPECT_NE(kept->warnings[0].find(c.reason), std::string::npos) << kept->warnings[0];
    // Kept means fitted as well as within the bounds: the centre within 6 of its errors.
    EXPECT_LT(((kept->b - c.b).array() / kept->b_std->array()).abs().maxCoeff(), 6.0) << c.reason;
    mo.bounds.strict = true;
    auto refused = MagCalibrator(mo);
    refused.add(x);
    auto cal = refused.finish();
    ASSERT_FALSE(cal) << c.reason;
    EXPECT_NE(cal.error().message.find(c.reason), std::string::npos) << cal.error().message;
    mo.bounds.enabled = false;
    auto unchecked = MagCalibrator(mo);
    unchecked.add(x);
    auto free = unchecked.finish();
    ASSERT_TRUE(free) << c.reason;
    EXPECT_TRUE(free->warnings.empty()) << c.reason;
  }
}

// The paper's worst case with its hard iron on every axis (150 uT each: 5.4x the field, beyond
// ArduPilot's 3.6x) calibrates by default, with the warning; the centre within 6 of its errors.
TEST(MagCalibrator, PapersWorstCaseCalibratesByDefault) {
  auto o = sim::worst_case(sim::Scenario::tumble, 7);
  o.hard_iron = 150 * std::sqrt(3.0);
  const MagData d = simulate_mag(o);
  MagCalibratorOptions mo;
  mo.fit.unit = "uT";
  mo.bounds = default_mag_bounds("uT");
  const Calibration cal = calibrate(d.x, mo);
  ASSERT_TRUE(cal.b_std);
  EXPECT_GT((cal.A * cal.b).norm() / cal.reference, 5.0);
  ASSERT_FALSE(cal.warnings.empty());
  EXPECT_NE(cal.warnings[0].find("the limit is 3.6x"), std::string::npos) << cal.warnings[0];
  EXPECT_LT(((cal.b - d.truth.b).array() / cal.b_std->array()).abs().maxCoeff(), 6.0);
}

// The coverage is reported, and low coverage is warned about.
TEST(MagCalibrator, CoverageReportedAndWarned) {
  const MagData d = upper_half(simulate_mag(hemisphere_tumble(3)));
  const Calibration cal = calibrate(d.x, {});
  ASSERT_TRUE(cal.magnetometer_quality);
  EXPECT_LT(cal.magnetometer_quality->coverage, 0.8);
  EXPECT_GT(cal.magnetometer_quality->coverage, 0.45);
  ASSERT_FALSE(cal.magnetometer_quality->missing.empty());
  EXPECT_EQ(cal.magnetometer_quality->missing[0].substr(0, 3), "-z ");
  const MagData six = simulate_mag(six_pose(3));
  const Calibration sparse = calibrate(six.x, {});
  ASSERT_TRUE(sparse.magnetometer_quality);
  EXPECT_LT(sparse.magnetometer_quality->coverage, 0.5);
  ASSERT_FALSE(sparse.warnings.empty());
  EXPECT_NE(sparse.warnings.back().find("cover only"), std::string::npos);
}

}  // namespace
}  // namespace triax
