#include "triax/fit/imu_calibration.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "test_helpers.hpp"
#include "triax/io/recording.hpp"
#include "triax/io/recording_merge.hpp"
#include "triax/model/ellipsoid.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

// The scenario: 0.002 g, 0.002 rad/s, 100 Hz, 36 poses of 3 s, moves of 2 s, 30 s
// initial rest; gyroscope scale errors of +-3 % and misalignment of +-0.01 rad.
sim::SimulationOptions scenario(std::uint64_t seed) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::imu;
  o.seed = seed;
  o.init_static_s = 30;
  o.gyro_scale = 0.03;
  o.gyro_misalignment = 0.01;
  return o;
}

struct ImuRun {
  sim::Simulation sim;
  ImuCalibration cal;
};

ImuRun run(const sim::SimulationOptions& o) {
  auto s = sim::simulate(o);
  EXPECT_TRUE(s) << s.error().message;
  auto cal = calibrate_imu(sim::to_recording(*s), {});
  EXPECT_TRUE(cal) << cal.error().message;
  return {*s, cal ? *cal : ImuCalibration{}};
}

// The rotation angle (degrees) of the orthogonal part of M.
double rotation_angle_deg(const Eigen::Matrix3d& M) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  return std::acos(std::clamp((R.trace() - 1) / 2, -1.0, 1.0)) * 180 / M_PI;
}

TEST(ImuCalibration, RecoversTheTruthOfAllThreeSensors) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const ImuRun r = run(scenario(seed));
    ASSERT_TRUE(r.cal.magnetometer && r.cal.alignment);
    const Calibration &ta = *r.sim.truth[Sensor::accelerometer], &tg = *r.sim.truth[Sensor::gyroscope],
                      &tm = *r.sim.truth[Sensor::magnetometer];
    const Calibration &a = r.cal.accelerometer, &g = r.cal.gyroscope, &m = *r.cal.magnetometer;
    EXPECT_GE(r.cal.poses.size(), 36u);
    EXPECT_LE(test::metric_error(a.A, ta.A), 2e-3) << seed;
    EXPECT_LE((a.b - ta.b).cwiseAbs().maxCoeff(), 2e-3) << seed;
    // Frame-free: the gyroscope relative to the accelerometer.
    EXPECT_LE((a.A.inverse() * g.A - ta.A.inverse() * tg.A).cwiseAbs().maxCoeff(), 5e-3) << seed;
    EXPECT_LE((g.b - tg.b).cwiseAbs().maxCoeff(), 5e-4) << seed;
    // The magnetometer: its centre within 6 standard errors, its frame within 0.5 deg of
    // the accelerometer's as the truth has it, the dip as simulated.
    ASSERT_TRUE(m.b_std);
    EXPECT_LT(((m.b - tm.b).array() / m.b_std->array()).abs().maxCoeff(), 6.0) << seed;
    EXPECT_LT(rotation_angle_deg((a.A.inverse() * m.A) * (ta.A.inverse() * tm.A).inverse()), 0.5) << seed;
    EXPECT_NEAR(r.cal.alignment->dip_deg, 62.0, 6 * r.cal.alignment->dip_std_deg) << seed;
    EXPECT_TRUE(r.cal.warnings.empty()) << r.cal.warnings.front();
  }
}

// Over 20 seeds the true errors divided by the reported standard errors have an RMS of
// 0.7-1.5, for every parameter group. The accelerometer's truth in the fit's frame is the
// upper-triangular factor of A^T A; the gyroscope's is that frame times A_a^-1 A_g.
// Squared z-scores of the accelerometer's and gyroscope's parameters against the truth, in
// the calibration's frame (the accelerometer's upper-triangular factor of A^T A).
struct ImuZ {
  double accel_A = 0, accel_b = 0, gyro_A = 0, gyro_b = 0;

  void add(const sim::Simulation& sim, const ImuCalibration& cal) {
    const Calibration &ta = *sim.truth[Sensor::accelerometer], &tg = *sim.truth[Sensor::gyroscope];
    const Calibration &a = cal.accelerometer, &g = cal.gyroscope;
    ASSERT_TRUE(a.A_std && a.b_std && g.A_std && g.b_std);
    const Eigen::Matrix3d U = model::upper_cholesky(ta.A.transpose() * ta.A);
    const Eigen::Matrix3d G = U * ta.A.inverse() * tg.A;
    for (int i = 0; i < 3; ++i) {
      for (int j = i; j < 3; ++j) accel_A += std::pow((a.A(i, j) - U(i, j)) / (*a.A_std)(i, j), 2) / 6;
      for (int j = 0; j < 3; ++j) gyro_A += std::pow((g.A(i, j) - G(i, j)) / (*g.A_std)(i, j), 2) / 9;
      accel_b += std::pow((a.b[i] - ta.b[i]) / (*a.b_std)[i], 2) / 3;
      gyro_b += std::pow((g.b[i] - tg.b[i]) / (*g.b_std)[i], 2) / 3;
    }
  }
};

TEST(ImuCalibration, StandardErrorsAreHonest) {
  ImuZ z;
  double zd = 0;
  int seeds = 20;
  for (std::uint64_t seed = 101; seed < 101 + static_cast<std::uint64_t>(seeds); ++seed) {
    const ImuRun r = run(scenario(seed));
    ASSERT_TRUE(r.cal.alignment);
    z.add(r.sim, r.cal);
    zd += std::pow((r.cal.alignment->dip_deg - 62.0) / r.cal.alignment->dip_std_deg, 2);
  }
  for (const auto& [name, sum] : {std::pair{"accel A", z.accel_A},
                                  {"accel b", z.accel_b},
                                  {"gyro A", z.gyro_A},
                                  {"gyro b", z.gyro_b},
                                  {"dip", zd}}) {
    const double rms = std::sqrt(sum / seeds);
    EXPECT_GT(rms, 0.7) << name;
    EXPECT_LT(rms, 1.5) << name;
  }
}

// A recording with turns of both kinds: 24 random poses, then Ferraris' six faces and a
// revolution about each axis (four steps with pauses, each ending a degree from where it
// began). With the angle stated, the three revolutions join the pose turns in one fit: found
// on every seed, the errors still honest over 10 seeds (RMS z 0.83 for A, 1.06 for b), and
// the scale no worse determined (slightly better, 1.53e-4 against 1.61e-4: a degree of end
// error in 360 weighs little beside 29 pose turns).
sim::SimulationOptions ferraris_scenario(std::uint64_t seed) {
  sim::SimulationOptions o = scenario(seed);
  o.scenario = sim::Scenario::ferraris;
  o.poses = 24;
  o.ferraris_end_error_deg = 1.0;
  return o;
}

// One such recording calibrated with the revolutions' angle stated, and without it.
struct FerrarisFits {
  sim::Simulation sim;
  ImuCalibration with_revolutions, poses_only;
};
std::optional<FerrarisFits> ferraris_fits(std::uint64_t seed) {
  auto s = sim::simulate(ferraris_scenario(seed));
  EXPECT_TRUE(s) << s.error().message;
  if (!s) return std::nullopt;
  ImuOptions options;
  options.turn_angle_deg = 360.0;
  auto both = calibrate_imu(sim::to_recording(*s), options);
  EXPECT_TRUE(both) << both.error().message;
  auto poses_only = calibrate_imu(sim::to_recording(*s), {});
  EXPECT_TRUE(poses_only) << poses_only.error().message;
  if (!both || !poses_only) return std::nullopt;
  return FerrarisFits{*s, *both, *poses_only};
}

// The three revolutions are found and fitted beside the turns between poses.
void expect_three_known_turns(const FerrarisFits& f) {
  ASSERT_EQ(f.with_revolutions.gyroscope.options.count("known_turns"), 1u);
  EXPECT_EQ(f.with_revolutions.gyroscope.options.at("known_turns"), "3");
  EXPECT_EQ(f.poses_only.gyroscope.options.count("known_turns"), 0u);
}

TEST(ImuCalibration, RevolutionsOfAKnownAngleJoinThePoseTurns) {
  const auto f = ferraris_fits(301);
  ASSERT_TRUE(f);
  expect_three_known_turns(*f);
}

// Over 10 seeds the errors with the revolutions stay honest, and smaller than the poses'
// alone.
TEST(ImuCalibration, RevolutionsOfAKnownAngleKeepHonestErrors) {
  ImuZ with, without;
  const int seeds = 10;
  double scale_std_with = 0, scale_std_without = 0;
  for (std::uint64_t seed = 301; seed < 301 + static_cast<std::uint64_t>(seeds); ++seed) {
    const auto f = ferraris_fits(seed);
    ASSERT_TRUE(f);
    expect_three_known_turns(*f);
    with.add(f->sim, f->with_revolutions);
    without.add(f->sim, f->poses_only);
    scale_std_with += f->with_revolutions.gyroscope.A_std->diagonal().mean();
    scale_std_without += f->poses_only.gyroscope.A_std->diagonal().mean();
  }
  for (const auto& [name, sum] : {std::pair{"gyro A", with.gyro_A}, {"gyro b", with.gyro_b}}) {
    const double rms = std::sqrt(sum / seeds);
    EXPECT_GT(rms, 0.7) << name;
    EXPECT_LT(rms, 1.5) << name;
  }
  EXPECT_LT(scale_std_with, scale_std_without);
}

// An error the model lacks: each pose's accelerometer carries its own offset of 3 mg (a
// mount that flexes, a pose not quite still), which also tilts the gravity directions the
// gyroscope's turns are fitted to. The reported errors (delete-a-pose and delete-a-turn
// jackknives over a white floor) must still cover the truth over 20 seeds.
TEST(ImuCalibration, ErrorsCoverPoseErrorsTheModelLacks) {
  ImuZ z;
  const int seeds = 20;
  for (std::uint64_t seed = 201; seed < 201 + static_cast<std::uint64_t>(seeds); ++seed) {
    auto s = sim::simulate(scenario(seed));
    ASSERT_TRUE(s) << s.error().message;
    sim::Random rng(seed);
    Eigen::Matrix3Xd& acc = *s->readings[Sensor::accelerometer];
    for (std::size_t k = 1; k < s->still.size(); ++k) {
      const Eigen::Vector3d offset = rng.normal3(0.003);
      for (std::size_t i = s->still[k].first; i < s->still[k].second; ++i)
        acc.col(static_cast<Eigen::Index>(i)) += offset;
    }
    auto cal = calibrate_imu(sim::to_recording(*s), {});
    ASSERT_TRUE(cal) << cal.error().message;
    z.add(*s, *cal);
  }
  for (const auto& [name, sum] : {std::pair{"accel A", z.accel_A}, {"accel b", z.accel_b}, {"gyro A", z.gyro_A}}) {
    const double rms = std::sqrt(sum / seeds);
    RecordProperty(name, std::to_string(rms));
    EXPECT_GT(rms, 0.6) << name;
    EXPECT_LT(rms, 1.6) << name;
  }
}

TEST(ImuCalibration, RefusesARecordingWithoutAnInitialRest) {
  auto o = scenario(3);
  auto s = sim::simulate(o);
  ASSERT_TRUE(s);
  io::Recording rec = sim::to_recording(*s);
  // Start in the middle of the first turn.
  const std::size_t cut = s->still[0].second + 100;
  for (auto& x : rec.sensors) {
    if (x) x = x->rightCols(x->cols() - static_cast<Eigen::Index>(cut)).eval();
  }
  rec.t_ns.erase(rec.t_ns.begin(), rec.t_ns.begin() + static_cast<std::ptrdiff_t>(cut));
  auto cal = calibrate_imu(rec, {});
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("no initial still period"), std::string::npos) << cal.error().message;
  // --init-static takes the first seconds as given (here a turn): not refused, but told.
  ImuOptions given;
  given.init_static_s = 0.5;
  auto forced = calibrate_imu(rec, given);
  ASSERT_FALSE(forced);
}

TEST(ImuCalibration, RefusesTooFewPoses) {
  auto o = scenario(4);
  o.poses = 8;
  auto s = sim::simulate(o);
  ASSERT_TRUE(s);
  auto cal = calibrate_imu(sim::to_recording(*s), {});
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("found at most 8 still poses"), std::string::npos) << cal.error().message;
  EXPECT_NE(cal.error().message.find("at least 12"), std::string::npos) << cal.error().message;
}

TEST(ImuCalibration, RefusesASaturatedGyroscope) {
  auto s = sim::simulate(scenario(5));
  ASSERT_TRUE(s);
  io::Recording rec = sim::to_recording(*s);
  rec[Sensor::gyroscope] = rec[Sensor::gyroscope].cwiseMin(1.0).cwiseMax(-1.0);
  auto cal = calibrate_imu(rec, {});
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("saturates"), std::string::npos) << cal.error().message;
}

// Poses that all lie on one great circle of gravity (tilts about x only): refused.
TEST(ImuCalibration, RefusesPosesThatDoNotSpan3D) {
  sim::Random rng(6);
  const double rate = 100;
  std::vector<double> angle;  // tilt about x, per sample
  auto hold = [&](double a, double s) {
    for (int i = 0; i < static_cast<int>(s * rate); ++i) angle.push_back(a);
  };
  hold(0, 30);
  double a = 0;
  for (int k = 0; k < 15; ++k) {
    const double next = rng.uniform(-M_PI, M_PI);
    for (int i = 0; i < 200; ++i) {
      const double tau = i / 200.0;
      angle.push_back(a + (next - a) * tau * tau * (3 - 2 * tau));
    }
    a = next;
    hold(a, 3);
  }
  io::Recording rec;
  rec.path = "tilts";
  rec.rate_hz = rate;
  const auto n = static_cast<Eigen::Index>(angle.size());
  Eigen::Matrix3Xd acc(3, n), gyr(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = angle[static_cast<std::size_t>(i)];
    const double w = i > 0 ? (t - angle[static_cast<std::size_t>(i - 1)]) * rate : 0.0;
    acc.col(i) = Eigen::Vector3d(0, std::sin(t), std::cos(t)) + rng.normal3(0.002);
    gyr.col(i) = Eigen::Vector3d(w, 0, 0) + rng.normal3(0.002);
    rec.t_ns.push_back(static_cast<std::int64_t>(i) * 10000000);
  }
  rec.sensors[Sensor::accelerometer] = acc;
  rec.sensors[Sensor::gyroscope] = gyr;
  auto cal = calibrate_imu(rec, {});
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("plane"), std::string::npos) << cal.error().message;
}

// Separate files on their own clocks: the merged recording calibrates as the joint one.
// One sensor of `joint`, every `step`-th sample, as a file of its own would hold it.
io::Recording every_nth(const io::Recording& joint, Sensor sensor, int step) {
  io::Recording out;
  out.path = std::string(to_string(sensor)) + ".csv";
  const Eigen::Matrix3Xd& x = joint[sensor];
  Eigen::Matrix3Xd kept(3, (x.cols() + step - 1) / step);
  for (Eigen::Index i = 0; i < kept.cols(); ++i) {
    kept.col(i) = x.col(i * step);
    out.t_ns.push_back(joint.t_ns[static_cast<std::size_t>(i * step)]);
  }
  out.sensors[sensor] = kept;
  out.rate_hz = joint.rate_hz / step;
  return out;
}

// Each sensor in a file of its own at its own rate, the gyroscope slower or faster than the
// accelerometer (magnetometer 20 Hz), as every_nth makes them from one 200 Hz simulation.
struct SeparateFiles {
  sim::Simulation sim;
  io::Recording acc, gyr, mag;
};
SeparateFiles separate_files(std::uint64_t seed, int acc_step, int gyr_step) {
  auto o = scenario(seed);
  o.rate_hz = 200;
  auto s = sim::simulate(o);
  EXPECT_TRUE(s) << s.error().message;
  const io::Recording joint = sim::to_recording(*s);
  return {*s, every_nth(joint, Sensor::accelerometer, acc_step), every_nth(joint, Sensor::gyroscope, gyr_step),
          every_nth(joint, Sensor::magnetometer, 10)};
}

// The files merge on the gyroscope's time base, cut to where both recorded, and calibrate;
// a magnetometer in the merged file as well as apart is refused, not fitted twice.
TEST(ImuCalibration, SeparateFilesAtTheirOwnRates) {
  for (const auto& [acc_step, gyr_step] : {std::pair{4, 1}, std::pair{1, 4}}) {
    const SeparateFiles f = separate_files(301, acc_step, gyr_step);
    auto merged = io::merge_imu(f.acc, f.gyr);
    ASSERT_TRUE(merged);
    EXPECT_EQ(merged->path, "accelerometer.csv + gyroscope.csv");
    EXPECT_EQ(merged->t_ns[1] - merged->t_ns[0], f.gyr.t_ns[1] - f.gyr.t_ns[0]);
    EXPECT_GE(merged->size(), f.gyr.size() - 3);
    auto cal = calibrate_imu(*merged, {}, &f.mag);
    ASSERT_TRUE(cal) << cal.error().message;
    ASSERT_TRUE(cal->magnetometer);
    EXPECT_TRUE(cal->magnetometer->b_std && cal->gyroscope.A_std && cal->gyroscope.b_std);
  }
  auto s = sim::simulate(scenario(7));
  ASSERT_TRUE(s);
  const io::Recording joint = sim::to_recording(*s);
  const io::Recording mag = every_nth(joint, Sensor::magnetometer, 1);
  auto twice = calibrate_imu(joint, {}, &mag);
  ASSERT_FALSE(twice);
  EXPECT_NE(twice.error().message.find("as well"), std::string::npos) << twice.error().message;
}

// The gyroscope and the magnetometer of separate files keep their own samples, so the
// standard errors stay honest over 20 seeds (the magnetometer interpolated at a 50 Hz
// accelerometer's stamps had offset errors of 2.0 standard errors; a 50 Hz gyroscope
// interpolated at 200 Hz would understate its bias's).
TEST(ImuCalibration, SeparateFilesAtTheirOwnRatesKeepHonestErrors) {
  for (const auto& [acc_step, gyr_step] : {std::pair{4, 1}, std::pair{1, 4}}) {
    double zm = 0, zg = 0, zgb = 0;
    const int seeds = 20;
    for (std::uint64_t seed = 301; seed < 301 + static_cast<std::uint64_t>(seeds); ++seed) {
      const SeparateFiles f = separate_files(seed, acc_step, gyr_step);
      auto merged = io::merge_imu(f.acc, f.gyr);
      ASSERT_TRUE(merged);
      EXPECT_EQ(merged->t_ns[1] - merged->t_ns[0], f.gyr.t_ns[1] - f.gyr.t_ns[0]);
      EXPECT_GE(merged->size(), f.gyr.size() - 3);
      auto cal = calibrate_imu(*merged, {}, &f.mag);
      ASSERT_TRUE(cal) << cal.error().message;
      const Calibration &ta = *f.sim.truth[Sensor::accelerometer], &tg = *f.sim.truth[Sensor::gyroscope],
                        &tm = *f.sim.truth[Sensor::magnetometer];
      const Calibration &g = cal->gyroscope, &m = *cal->magnetometer;
      const Eigen::Matrix3d U = model::upper_cholesky(ta.A.transpose() * ta.A);
      const Eigen::Matrix3d G = U * ta.A.inverse() * tg.A;
      for (int i = 0; i < 3; ++i) {
        zm += std::pow((m.b[i] - tm.b[i]) / (*m.b_std)[i], 2) / 3;
        zgb += std::pow((g.b[i] - tg.b[i]) / (*g.b_std)[i], 2) / 3;
        for (int j = 0; j < 3; ++j) zg += std::pow((g.A(i, j) - G(i, j)) / (*g.A_std)(i, j), 2) / 9;
      }
    }
    for (const auto& [name, z] : {std::pair{"magnetometer b", zm}, {"gyro A", zg}, {"gyro b", zgb}}) {
      const double rms = std::sqrt(z / seeds);
      EXPECT_GT(rms, 0.7) << name << ", accelerometer every " << acc_step << ", gyroscope every " << gyr_step;
      EXPECT_LT(rms, 1.5) << name << ", accelerometer every " << acc_step << ", gyroscope every " << gyr_step;
    }
  }
}

TEST(ImuCalibration, SeparateRecordingsMergedByTime) {
  auto s = sim::simulate(scenario(7));
  ASSERT_TRUE(s);
  const io::Recording joint = sim::to_recording(*s);
  io::Recording acc = joint, gyr = joint;
  acc.sensors[Sensor::gyroscope].reset();
  acc.sensors[Sensor::magnetometer].reset();
  gyr.sensors[Sensor::accelerometer].reset();
  gyr.sensors[Sensor::magnetometer].reset();
  auto merged = io::merge_by_time(acc, {gyr});
  ASSERT_TRUE(merged) << merged.error().message;
  EXPECT_EQ((merged->operator[](Sensor::gyroscope) - joint[Sensor::gyroscope]).cwiseAbs().maxCoeff(), 0.0);
  // A clock late by half a sample: the overlap starts at the accelerometer's second
  // sample, and each gyroscope value is halfway between two readings.
  io::Recording late = gyr;
  for (auto& t : late.t_ns) t += 5000000;
  auto shifted = io::merge_by_time(acc, {late});
  ASSERT_TRUE(shifted);
  const Eigen::Matrix3Xd& g = joint[Sensor::gyroscope];
  EXPECT_NEAR(shifted->operator[](Sensor::gyroscope)(0, 1000), 0.5 * (g(0, 1000) + g(0, 1001)), 1e-12);
  EXPECT_EQ(shifted->size(), joint.size() - 1);
}

// A real recording: the imu_tk Xsens data (an excerpt kept in tests/data with its
// licence). The scales must land within 1 % of the datasheet figures imu_tk's MATLAB
// script quotes (accelerometer 415, 413, 415 counts per m/s^2; gyroscope 4778, 4758, 4766
// counts per rad/s); on the whole file triax finds 414.4, 412.0, 414.6 and 4779, 4764, 4772.
TEST(ImuCalibration, RealXsensExcerpt) {
  io::LoadOptions lo;
  lo.required = {Sensor::accelerometer, Sensor::gyroscope};
  auto rec = io::load_recording(TRIAX_TEST_DATA "/xsens_excerpt.txt", lo);
  ASSERT_TRUE(rec) << rec.error().message;
  ImuOptions o;
  o.gravity = 9.81744;
  o.accel_unit = "m/s^2";
  auto cal = calibrate_imu(*rec, o);
  ASSERT_TRUE(cal) << cal.error().message;
  EXPECT_GE(cal->poses.size(), 12u);
  const Eigen::Vector3d acc_ds(415, 413, 415), gyro_ds(4778, 4758, 4766);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(1 / cal->accelerometer.A(k, k), acc_ds[k], 0.01 * acc_ds[k]);
    EXPECT_NEAR(1 / cal->gyroscope.A(k, k), gyro_ds[k], 0.01 * gyro_ds[k]);
  }
  EXPECT_LT(cal->accelerometer.stats.norm_rms_after, 1e-3);
  // The gyroscope's figure is the turns' misfit, in its own place: the fit lowers it.
  ASSERT_TRUE(cal->gyroscope.stats.turn_misfit);
  EXPECT_LT(cal->gyroscope.stats.turn_misfit->after_rad, cal->gyroscope.stats.turn_misfit->before_rad);
  EXPECT_EQ(cal->gyroscope.stats.norm_rms_after, 0.0);
}

// ImuOptions out of range are refused with their value (and the magnetometer's too).
TEST(ImuCalibration, OptionsOutOfRangeAreRefused) {
  ImuOptions o;
  o.gravity = -9.81;
  EXPECT_EQ(o.validate().error().message, "gravity -9.81: expected a finite number > 0");
  o = {};
  o.threshold_factors = {};
  EXPECT_EQ(o.validate().error().message, "no threshold factors to sweep: give at least one");
  o = {};
  o.threshold_factors = {2, 0.5};
  EXPECT_EQ(o.validate().error().message, "threshold factor 0.5: expected > 1");
  o = {};
  o.min_poses = 0;
  EXPECT_EQ(o.validate().error().message, "0 still poses at least: expected >= 1");
  o = {};
  o.magnetometer.per_cell = 0;
  EXPECT_EQ(o.validate().error().message, "0 samples per direction cell: expected >= 1");
  o = {};
  o.turn_angle_deg = 5;
  EXPECT_EQ(o.validate().error().message,
            "turn angle 5 deg: expected a known angle of at least 30 deg (a revolution: 360)");
  EXPECT_TRUE(ImuOptions{}.validate());
  // calibrate_imu says so before reading a sample.
  io::Recording empty;
  o = {};
  o.gravity = std::nan("");
  auto cal = calibrate_imu(empty, o);
  ASSERT_FALSE(cal);
  EXPECT_EQ(cal.error().message, "gravity nan: expected a finite number > 0");
}

}  // namespace
}  // namespace triax
