#include "triax/fit/gyro_known_turns.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_helpers.hpp"
#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

// Ferraris' protocol with a real gyroscope's errors: 3 % scale, 0.01 rad misalignment, and
// each revolution ending a degree (standard deviation) from where it began.
sim::SimulationOptions ferraris(std::uint64_t seed) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::ferraris;
  o.seed = seed;
  o.init_static_s = 30.0;
  o.gyro_scale = 0.03;
  o.gyro_misalignment = 0.01;
  o.ferraris_end_error_deg = 1.0;
  return o;
}

struct SimulatedRun {
  io::Recording rec;
  Calibration truth;
};

SimulatedRun simulate_run(const sim::SimulationOptions& o) {
  auto s = sim::simulate(o);
  EXPECT_TRUE(s) << s.error().message;
  return {sim::to_recording(*s), *s->truth[Sensor::gyroscope]};
}

// The turns are found without sections: one per axis, of four steps, about the axis that
// is up; A and b lie within their reported errors over 20 seeds (RMS z near 1: the errors
// are neither flattering nor padded).
TEST(GyroKnownTurns, RecoversTheFullAWithinItsErrors) {
  double z2 = 0.0, bz2 = 0.0;
  int n = 0, nb = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const SimulatedRun run = simulate_run(ferraris(seed));
    KnownTurnOptions options;
    auto cal = calibrate_gyro_known_turns(run.rec, options);
    ASSERT_TRUE(cal) << cal.error().message;
    ASSERT_EQ(cal->turns.size(), 3u);
    for (int k = 0; k < 3; ++k) {
      const KnownTurn& t = cal->turns[static_cast<std::size_t>(k)];
      EXPECT_EQ(t.steps, 4u);
      EXPECT_GT(t.axis[k], 0.999) << "turn " << k;
      EXPECT_NEAR(t.angle_rad, 2 * M_PI, 1e-12);
    }
    EXPECT_TRUE(cal->accelerometer.has_value());
    const Calibration& g = cal->gyroscope;
    EXPECT_GT(g.A.determinant(), 0);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        const double z = (g.A(i, j) - run.truth.A(i, j)) / (*g.A_std)(i, j);
        z2 += z * z;
        ++n;
      }
      const double zb = (g.b[i] - run.truth.b[i]) / (*g.b_std)[i];
      bz2 += zb * zb;
      ++nb;
    }
  }
  // RMS z of 180 (60) standard normals: within 2.5 standard deviations of 1, sqrt(1/(2n)).
  const double rms = std::sqrt(z2 / n), rms_b = std::sqrt(bz2 / nb);
  EXPECT_NEAR(rms, 1.0, 2.5 * std::sqrt(1.0 / (2 * n))) << "A";
  EXPECT_NEAR(rms_b, 1.0, 2.5 * std::sqrt(1.0 / (2 * nb))) << "b";
}

// Revolutions run clockwise against a stated +360: said, and never a mirrored A.
// Options out of range are refused with their value, before any turn is looked for.
TEST(GyroKnownTurns, OptionsOutOfRangeAreRefused) {
  const SimulatedRun run = simulate_run(ferraris(1));
  const auto refusal = [&](KnownTurnOptions o) {
    auto cal = calibrate_gyro_known_turns(run.rec, o);
    return cal ? std::string("accepted") : cal.error().message;
  };
  KnownTurnOptions o;
  o.angle_deg = 10;
  EXPECT_EQ(refusal(o), "turn angle 10 deg: expected a known angle of at least 30 deg (a revolution: 360)");
  o = {};
  o.angle_std_deg = 0;
  EXPECT_EQ(refusal(o), "turn angle standard deviation 0 deg: expected > 0");
  o = {};
  o.far_fraction = 0;
  EXPECT_EQ(refusal(o), "far fraction 0: expected a share of the turn in (0, 1]");
  o = {};
  o.max_axis_deg = 120;
  EXPECT_EQ(refusal(o), "largest axis angle 120 deg: expected in (0, 90]");
  o = {};
  o.unit = "rpm";
  EXPECT_EQ(refusal(o), "unit \"rpm\": the turns give A in rad/s or deg/s");
  EXPECT_EQ(refusal({}), "accepted");
}

TEST(GyroKnownTurns, TurnsThatRanTheOtherWayAreNamedNotMirrored) {
  sim::SimulationOptions o = ferraris(3);
  o.ferraris_sense = -1;
  const SimulatedRun run = simulate_run(o);
  auto cal = calibrate_gyro_known_turns(run.rec, {});
  ASSERT_TRUE(cal) << cal.error().message;
  EXPECT_GT(cal->gyroscope.A.determinant(), 0);
  EXPECT_LT(((cal->gyroscope.A - run.truth.A).array() / cal->gyroscope.A_std->array()).abs().maxCoeff(), 5.0);
  bool said = false;
  for (const auto& w : cal->gyroscope.warnings) said = said || w.find("ran the other way") != std::string::npos;
  EXPECT_TRUE(said);
  for (const auto& t : cal->turns) EXPECT_NEAR(t.angle_rad, -2 * M_PI, 1e-12);
}

TEST(GyroKnownTurns, WithoutRevolutionsItSaysWhatIsMissing) {
  sim::SimulationOptions o = ferraris(1);
  o.scenario = sim::Scenario::six_position;
  const SimulatedRun run = simulate_run(o);
  auto cal = calibrate_gyro_known_turns(run.rec, {});
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("turns about three independent axes"), std::string::npos) << cal.error().message;
}

// With the input's unit known, a turn far from the stated angle is refused, named.
TEST(GyroKnownTurns, ATurnFarFromTheStatedAngleIsNamed) {
  const SimulatedRun run = simulate_run(ferraris(2));
  KnownTurnOptions options;
  options.angle_deg = 180.0;
  options.input_unit = "rad/s";
  auto cal = calibrate_gyro_known_turns(run.rec, options);
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("integrates to 3"), std::string::npos) << cal.error().message;
  EXPECT_NE(cal.error().message.find("not 180 deg"), std::string::npos) << cal.error().message;
}

TEST(GyroKnownTurns, WithoutTheSampleTimesItSaysSo) {
  SimulatedRun run = simulate_run(ferraris(5));
  run.rec.t_ns.clear();
  run.rec.rate_hz = 0;
  auto cal = calibrate_gyro_known_turns(run.rec, {});
  ASSERT_FALSE(cal);
  EXPECT_TRUE(test::mentions(cal.error(), "LoadOptions::rate_hz")) << cal.error().message;
}

TEST(GyroKnownTurns, SectionsThatDoNotFitTheRecordingAreNamed) {
  const SimulatedRun run = simulate_run(ferraris(6));
  KnownTurnOptions options;
  options.sections = {{"x_p", 0, 100}, {"x_up", 100, 200}};
  auto unknown = calibrate_gyro_known_turns(run.rec, options);
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("section \"x_up\": expected imucal's names"), std::string::npos);
  options.sections = {{"x_p", 0, 100}, {"x_rot", 100, 99999}};
  auto outside = calibrate_gyro_known_turns(run.rec, options);
  ASSERT_FALSE(outside);
  EXPECT_NE(outside.error().message.find("is not within the recording's"), std::string::npos);
  options.sections = {{"x_p", 0, 100}, {"x_rot", 100, 200}};
  auto faces = calibrate_gyro_known_turns(run.rec, options);
  ASSERT_FALSE(faces);
  EXPECT_NE(faces.error().message.find("no section x_a"), std::string::npos) << faces.error().message;
}

// A turn not about the vertical (here: the gyroscope's x and y wired swapped, so the x
// revolution reads about y) is refused, named, not fitted.
TEST(GyroKnownTurns, ATurnNotAboutTheVerticalIsNamed) {
  SimulatedRun run = simulate_run(ferraris(8));
  auto& w = *run.rec.sensors[Sensor::gyroscope];
  w.row(0).swap(w.row(1));
  auto cal = calibrate_gyro_known_turns(run.rec, {});
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("is not about the vertical: its rotation lies 90 deg from it"), std::string::npos)
      << cal.error().message;
}

TEST(GyroKnownTurns, ASaturatedGyroscopeIsRefused) {
  SimulatedRun run = simulate_run(ferraris(4));
  auto& w = *run.rec.sensors[Sensor::gyroscope];
  w = w.cwiseMin(1.0).cwiseMax(-1.0);  // the revolutions peak near 2.4 rad/s
  auto cal = calibrate_gyro_known_turns(run.rec, {});
  ASSERT_FALSE(cal);
  EXPECT_NE(cal.error().message.find("saturated"), std::string::npos) << cal.error().message;
}

// imucal's annotated example (raw counts, 204.8 Hz, cut into sections named in `part`):
// its turns integrate to +360 deg, so imucal's default -360 gives it a mirrored answer
// (R_g with diagonal -1, det < 0). Told -360, triax says the turns ran the other way and
// returns det > 0; with imucal's axes (ideal) it gives imucal's scale and misalignment,
// (pi / 180) inv(-R_g) inv(K_g), within its standard errors, and imucal's bias exactly (both
// the mean over the six faces). imucal's model has a g-sensitivity term triax's has not.
TEST(GyroKnownTurns, ImucalsAnnotatedSessionGivesImucalsGyroscope) {
  const std::string dir = std::string(TRIAX_TEST_DATA) + "/real/";
  io::LoadOptions lo;
  lo.read_time = false;
  lo.rate_hz = 204.8;
  auto rec = io::load_recording(dir + "imucal_annotated_session.csv", lo);
  ASSERT_TRUE(rec) << rec.error().message;
  auto sections = io::sections_from_label_column(dir + "imucal_annotated_session.csv", "part", rec->size());
  ASSERT_TRUE(sections) << sections.error().message;
  EXPECT_EQ(sections->size(), 9u);
  std::ifstream in(dir + "imucal_reference_result.json");
  const auto ref = nlohmann::json::parse(in);
  Eigen::Matrix3d K, R;
  Eigen::Vector3d b;
  for (int i = 0; i < 3; ++i) {
    b[i] = ref["b_g"][i].get<double>();
    for (int j = 0; j < 3; ++j) {
      K(i, j) = ref["K_g"][i][j].get<double>();
      R(i, j) = ref["R_g"][i][j].get<double>();
    }
  }
  EXPECT_LT(R.determinant(), 0);  // imucal's answer is mirrored
  const Eigen::Matrix3d imucal = M_PI / 180 * (-R).inverse() * K.inverse();
  KnownTurnOptions options;
  options.angle_deg = -360.0;
  options.sections = *sections;
  options.ideal_axes = true;
  auto cal = calibrate_gyro_known_turns(*rec, options);
  ASSERT_TRUE(cal) << cal.error().message;
  const Calibration& g = cal->gyroscope;
  bool said = false;
  for (const auto& w : g.warnings) said = said || w.find("ran the other way") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_GT(g.A.determinant(), 0);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(g.b[i], b[i], 1e-9 * std::abs(b[i]));
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(g.A(i, j), imucal(i, j), 3 * (*g.A_std)(i, j)) << i << "," << j;
  }
  // The measured axes (the default) keep the scale; the misalignment moves by how far each
  // face's up lies from the accelerometer's axis (0.3 deg on x_p).
  options.ideal_axes = false;
  auto measured = calibrate_gyro_known_turns(*rec, options);
  ASSERT_TRUE(measured) << measured.error().message;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(measured->gyroscope.A(i, i), imucal(i, i), 3 * (*g.A_std)(i, i));
}

}  // namespace
}  // namespace triax
