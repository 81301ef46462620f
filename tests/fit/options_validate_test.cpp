// Every fit's Options say what is wrong with them, in the library's words, and the fit that
// takes them refuses them before any work (no silent repair).
#include <gtest/gtest.h>

#include <cmath>

#include "triax/fit/accel_poses.hpp"
#include "triax/fit/gyro_rotation.hpp"
#include "triax/fit/mag_ml.hpp"
#include "triax/fit/mag_planar.hpp"

namespace triax {
namespace {

std::string refusal(const Status& s) { return s ? "" : s.error().message; }

TEST(OptionsValidate, PoseFit) {
  EXPECT_EQ(refusal(PoseFitOptions{}.validate()), "");
  PoseFitOptions o;
  o.gravity = -9.81;
  EXPECT_EQ(refusal(o.validate()), "gravity -9.81: expected a finite number > 0");
  o = {};
  o.gravity = NAN;
  EXPECT_EQ(refusal(o.validate()), "gravity nan: expected a finite number > 0");
  o = {};
  o.loss_scale = -1;
  EXPECT_EQ(refusal(o.validate()), "loss scale -1: expected a finite number >= 0 (0: 3 robust sigmas of the start)");
  o = {};
  o.max_iterations = 0;
  EXPECT_EQ(refusal(o.validate()), "0 iterations at most: expected >= 1");
  // The fit itself refuses them, before it counts the poses.
  auto fit = fit_accel_poses({}, o);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().message, "0 iterations at most: expected >= 1");
}

TEST(OptionsValidate, Planar) {
  EXPECT_EQ(refusal(PlanarOptions{}.validate()), "");
  PlanarOptions o;
  o.max_axis_ratio = INFINITY;  // never refused
  o.max_tilt_spread = INFINITY;
  EXPECT_EQ(refusal(o.validate()), "");
  o.max_axis_ratio = 0.5;
  EXPECT_EQ(refusal(o.validate()), "largest axis ratio 0.5: expected >= 1 (infinity: never refused)");
  o = {};
  o.max_tilt_spread = 0;
  EXPECT_EQ(refusal(o.validate()), "largest tilt spread 0: expected > 0 (infinity: never refused)");
  o = {};
  o.loss_scale = INFINITY;
  EXPECT_EQ(refusal(o.validate()),
            "loss scale inf: expected a finite number >= 0 (0: 3 robust sigmas of the start's residual)");
  auto fit = fit_planar(Eigen::Matrix3Xd::Zero(3, 100), o);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().message, refusal(o.validate()));
}

TEST(OptionsValidate, GyroRotation) {
  EXPECT_EQ(refusal(GyroRotationOptions{}.validate()), "");
  GyroRotationOptions o;
  o.bias.x() = NAN;
  EXPECT_EQ(refusal(o.validate()), "the gyroscope's bias: expected finite numbers");
  o = {};
  o.bias_std = Eigen::Vector3d(1e-4, -1e-4, 1e-4);
  EXPECT_EQ(refusal(o.validate()), "the bias's standard error: expected finite numbers >= 0");
  o = {};
  KnownAngleTurn turn;
  turn.angle_rad = 2 * M_PI;
  turn.angle_std_rad = 0.01;
  o.known_turns = {turn, turn};
  EXPECT_EQ(refusal(o.validate()), "");
  o.known_turns[1].axis = Eigen::Vector3d(0, 0, 2);
  EXPECT_EQ(refusal(o.validate()), "known turn 2: its axis has the length 2, expected a unit vector");
  o.known_turns[1] = turn;
  o.known_turns[1].angle_std_rad = 0;
  EXPECT_EQ(refusal(o.validate()), "known turn 2: the angle's standard error 0 rad, expected a finite number > 0");
  o.known_turns[1] = turn;
  o.known_turns[0].angle_rad = INFINITY;
  EXPECT_EQ(refusal(o.validate()), "known turn 1: expected a finite integral and angle");
  auto fit = fit_gyro_rotations(Eigen::Matrix3Xd::Zero(3, 10), std::vector<double>(10, 0.0), {}, o);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().message, "known turn 1: expected a finite integral and angle");
}

TEST(OptionsValidate, Ml) {
  EXPECT_EQ(refusal(MlOptions{}.validate()), "");
  MlOptions o;
  o.model = MagModel::planar;
  EXPECT_EQ(refusal(o.validate()), "model planar: the ellipse of one turn is fit_planar's, not ml's");
  o = {};
  o.tolerance = 0;
  EXPECT_EQ(refusal(o.validate()), "solver tolerance 0: expected a relative change in (0, 1)");
  o = {};
  o.loss_scale = NAN;
  EXPECT_EQ(refusal(o.validate()),
            "loss scale nan: expected a finite number >= 0 (0: 3x the start's robust residual spread)");
  Calibration start;
  start.reference = 1;
  auto fit = fit_ml(Eigen::Matrix3Xd::Zero(3, 100), start, o);
  ASSERT_FALSE(fit);
  EXPECT_EQ(fit.error().message, refusal(o.validate()));
}

}  // namespace
}  // namespace triax
