// The gyroscope's full A from turns of a known angle: Ferraris' protocol (and imucal's),
// found in the recording without annotations.
//
// A revolution about the vertical leaves gravity where it was, so it tells the pose-to-pose
// method nothing; its angle, though, is known. For a turn about an axis fixed in the body,
// the calibrated rate integrates to the rotation vector:
//
//   A * v_k = theta_k e_k,     v_k = sum_i (w_i - b) dt_i   over the turn,
//
// with e_k the axis (the up direction during the turn, from the calibrated accelerometer:
// A maps into the accelerometer's frame) and theta_k the stated angle. Three turns about
// independent axes give A = Theta V^-1; more give it by least squares, A = Theta V^+.
//
// Finding the turns: still intervals in a row whose gravity directions agree (within
// `same_pose_deg`) are one pose turned about the vertical, the moves between them steps of
// one turn (an operator's four quarter turns with pauses sum to the revolution: turns about
// one axis add). A pose's steps summing to little (a quarter of the largest turn) are a
// re-settle, not a turn. A turn whose integrated rate lies more than `max_axis_deg` from the
// vertical is no turn about one axis: refused.
//
// The sense: each turn's sign is the data's (v_k . e_k, the gyroscope's axes near the
// accelerometer's, as on every IMU), the stated magnitude; a stated sign the data contradict
// is named ("the turns ran the other way") and never turned into a mirrored A (det < 0 is
// refused). Errors: the rate noise integrated over each turn (white, from the still samples),
// the bias's own error times each turn's length, and `angle_std_deg` for how well a turn
// ends where it began (by eye against an edge: about a degree), propagated through A =
// Theta V^+ to first order. The accelerometer's own error in e_k is left out (its angle
// errors are 10^-4 rad where the six faces fitted it).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/io/recording.hpp"
#include "triax/io/sections.hpp"
#include "triax/static/static_detector.hpp"

namespace triax {

struct KnownTurnOptions {
  double angle_deg = 360.0;                  // the stated angle of each turn; its sign is checked, not trusted
  double angle_std_deg = 1.0;                // how far a turn may end from where it began
  StaticOptions still;                       // the detection (the gyroscope must be still too)
  double same_pose_deg = 5.0;                // still poses this close in gravity's direction are one pose
  std::string input_unit;                    // "rad/s" or "deg/s" checks each turn's angle before the fit; empty: raw
  std::string unit = "rad/s";                // what A maps to: "rad/s" or "deg/s"
  double far_fraction = 0.25;                // a turn off its stated angle by more (input unit known) is refused
  double max_axis_deg = 20.0;                // a turn whose rotation lies further from the vertical is refused
  std::optional<Calibration> accelerometer;  // else fitted from the six faces, else the raw directions
  // imucal's sections instead of finding them: the still faces x_p, x_a, y_p, y_a, z_p, z_a
  // (_p: that axis up) and the turns x_rot, y_rot, z_rot (about that axis, that axis up),
  // each integrated whole.
  std::vector<io::Section> sections;
  // The turns' axes the accelerometer's own (+x for a turn with x up), as imucal assumes,
  // instead of the up direction measured on the face: the same where the faces lie square
  // with the sensor's axes; where a face is tilted the device still turns about the vertical,
  // which the measured direction follows.
  bool ideal_axes = false;

  Status validate() const;
};

struct KnownTurn {
  std::size_t begin = 0, end = 0;                      // samples integrated: the moves between the first and last pause
  std::size_t steps = 0;                               // moves joined
  double begin_s = 0, end_s = 0;                       // from the first sample
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();  // sum (w - b) dt, input units x s
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();     // up during the turn, accelerometer frame
  double angle_rad = 0.0;                              // signed: the stated magnitude, the data's sense
  double fitted_angle_rad = 0.0;                       // e . A v after the fit
};

struct KnownTurnCalibration {
  Calibration gyroscope;                     // A, b and their standard errors, method "known-turns"
  std::optional<Calibration> accelerometer;  // as fitted from the faces, when it was
  std::vector<KnownTurn> turns;
  StaticDetection detection;
};

// The turns about the vertical among still poses (`still` found with the gyroscope still
// too): runs of poses in one gravity direction, their moves integrated bias-free; no angle
// assigned yet, re-settles included.
std::vector<KnownTurn> find_vertical_turns(const io::Recording& recording, const std::vector<StaticInterval>& still,
                                           const Calibration& accelerometer, const Eigen::Vector3d& bias,
                                           double same_pose_deg);

// Needs the gyroscope and the accelerometer at the same instants, and the sample times.
Expected<KnownTurnCalibration> calibrate_gyro_known_turns(const io::Recording& recording,
                                                          const KnownTurnOptions& options);

}  // namespace triax
