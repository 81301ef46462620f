#include "triax/fit/imu_calibration.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <optional>
#include <thread>

#include "option_checks.hpp"
#include "triax/fit/accel_norm.hpp"
#include "triax/fit/gyro_known_turns.hpp"
#include "triax/fit/gyro_rotation.hpp"

namespace triax {
namespace {

// The axis and value where `x` sits at its extreme for 3 or more samples in a row: what
// a clipped sensor does in a fast turn (noise never repeats a value at the extreme).
std::optional<std::pair<int, double>> saturation(const Eigen::Matrix3Xd& x) {
  for (int k = 0; k < 3; ++k) {
    const double hi = x.row(k).maxCoeff(), lo = x.row(k).minCoeff();
    for (double extreme : {hi, lo}) {
      int run = 0;
      for (Eigen::Index i = 0; i < x.cols(); ++i) {
        run = x(k, i) == extreme ? run + 1 : 0;
        if (run >= 3) return std::make_pair(k, extreme);
      }
    }
  }
  return std::nullopt;
}

std::vector<double> seconds(const io::Recording& rec) {
  std::vector<double> t(rec.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = rec.time_s(i);
  return t;
}

Eigen::Vector3d mean_of(const Eigen::Matrix3Xd& x, std::size_t begin, std::size_t end) {
  return x.middleCols(static_cast<Eigen::Index>(begin), static_cast<Eigen::Index>(end - begin)).rowwise().mean();
}

// The revolutions of the stated angle inside the poses: the moves between gyroscope-still
// intervals in one gravity direction, each taken when the pose turns' own A makes it the stated
// angle within a quarter (a re-settle or a yaw of a few degrees is none) about the vertical
// within 20 degrees (a wobble is none).
Expected<std::pair<std::vector<KnownAngleTurn>, std::vector<std::string>>> known_angle_turns(
    const io::Recording& rec, const ImuOptions& o, const ImuCalibration& out, const GyroRotationOptions& go,
    const std::vector<double>& t, const std::vector<PoseTurn>& turns) {
  StaticOptions so = o.still;
  so.use_gyro = true;
  so.threshold_factor = out.threshold_factor;
  auto still = detect_static(rec, so);
  if (!still) return still.error();
  auto first = fit_gyro_rotations(rec[Sensor::gyroscope], t, turns, go);
  if (!first) return first.error();
  const double stated = std::abs(*o.turn_angle_deg) * M_PI / 180;
  std::pair<std::vector<KnownAngleTurn>, std::vector<std::string>> found;
  std::size_t against = 0;
  for (const KnownTurn& v : find_vertical_turns(rec, still->intervals, out.accelerometer, go.bias, 5.0)) {
    const Eigen::Vector3d rotation = first->A * v.integral;
    const double angle = rotation.norm();
    if (std::abs(angle - stated) > 0.25 * stated) continue;
    if (std::abs(rotation.dot(v.axis)) < angle * std::cos(20 * M_PI / 180)) continue;  // not about the vertical
    const double sign = v.integral.dot(v.axis) < 0 ? -1.0 : 1.0;
    against += (sign < 0) != (*o.turn_angle_deg < 0) ? 1 : 0;
    found.first.push_back({v.integral, v.axis, sign * stated, o.turn_angle_std_deg * M_PI / 180});
  }
  if (found.first.empty()) {
    found.second.push_back(
        fmt::format("no revolution of {:g} deg about the vertical was found: the gyroscope rests "
                    "on the turns between poses alone",
                    std::abs(*o.turn_angle_deg)));
  } else if (against == found.first.size()) {
    found.second.push_back(fmt::format("the revolutions ran the other way: {:+g} deg, not {:+g} deg as stated",
                                       -*o.turn_angle_deg, *o.turn_angle_deg));
  }
  return found;
}

// 1. The initial still period: out.initial, its source and a warning when it is short.
Status find_initial_still(const io::Recording& rec, const ImuOptions& o, ImuCalibration& out) {
  // Found with the gyroscope too (its bias wants it still), and trimmed by a window and
  // the interval trim at the end: the last still windows reach into the first turn.
  StaticOptions init_options = o.still;
  init_options.use_gyro = true;
  auto first = detect_static(rec, init_options);
  if (!first) return first.error();
  if (o.init_static_s > 0) {
    std::size_t end = 0;
    while (end < rec.size() && rec.time_s(end) < o.init_static_s) ++end;
    out.initial = {0, end};
    out.initial_source = "given";
  } else if (first->initial) {
    const auto trim = first->window + static_cast<std::size_t>(std::lround(o.still.trim_s * rec.rate_hz));
    out.initial = {first->initial->first, first->initial->second > trim ? first->initial->second - trim : 0};
    out.initial_source = "detected";
  } else {
    return (Message{} << rec.path
                      << ": no initial still period: the recording must start with the sensor at rest (imu_tk asks "
                         "for 30-50 s), or give "
                      << ask_for("ImuOptions::init_static_s", "SECONDS"))
        .error(ErrorCode::not_determined);
  }
  const std::size_t n_init = out.initial.second - out.initial.first;
  const double init_s = rec.time_s(out.initial.second - 1) - rec.time_s(out.initial.first);
  if (n_init < 10 || init_s < 2) {
    return Error{fmt::format("{}: the initial still period lasts {:.2f} s; at least 2 s are needed (30 s is better)",
                             rec.path, init_s)};
  }
  if (init_s < 10) {
    out.warnings.push_back(
        fmt::format("the initial still period lasts only {:.1f} s: the gyroscope bias is as good "
                    "as its length (imu_tk asks for 30-50 s)",
                    init_s));
  }

  return Ok{};
}

// 2. The threshold sweep: out.poses, threshold_factor, sweep and accelerometer; returns the
// poses at the smallest multiple (their quiet cores bound the turns).
Expected<std::vector<StaticInterval>> sweep_thresholds(const io::Recording& rec, const ImuOptions& o,
                                                       ImuCalibration& out) {
  PoseFitOptions pf;
  pf.gravity = o.gravity;
  pf.unit = o.accel_unit;
  pf.loss = o.accel_loss;
  std::optional<Calibration> best;
  std::size_t most_poses = 0;
  std::vector<StaticInterval> strictest;  // at the smallest multiple: the poses' quiet cores
  double smallest = INFINITY;
  std::optional<Error> fit_error;  // why the accelerometer could not be fitted, where it could not
  for (double factor : o.threshold_factors) {
    StaticOptions so = o.still;
    so.threshold_factor = factor;
    auto det = detect_static(rec, so);
    if (!det) return det.error();
    if (factor < smallest) smallest = factor, strictest = det->intervals;
    ThresholdTrial trial{factor, det->intervals.size(), 0.0};
    most_poses = std::max(most_poses, trial.poses);
    if (trial.poses >= o.min_poses) {
      auto cal = fit_accel_poses(interval_means(det->intervals, Sensor::accelerometer), pf);
      if (!cal) fit_error = cal.error();
      if (cal) {
        trial.residual = cal->stats.norm_rms_after;
        if (!best || trial.residual < best->stats.norm_rms_after) {
          best = std::move(*cal);
          out.threshold_factor = factor;
          out.poses = det->intervals;
        }
      }
    }
    out.sweep.push_back(trial);
  }
  if (!best && fit_error) return fit_error->prefixed(rec.path + ": ");
  if (!best) {
    return Error{
        fmt::format("{}: found at most {} still poses over the threshold sweep; the calibration needs at "
                    "least {} (hold each pose 1-5 s, then turn to the next)",
                    rec.path, most_poses, o.min_poses)};
  }
  const std::vector<Eigen::Vector3d> acc_means = interval_means(out.poses, Sensor::accelerometer);
  const double spread = pose_spread(acc_means, best->b);
  if (spread < 0.02) {
    return Error{
        fmt::format("{}: the still poses do not span 3-D (spread {:.3f} of 1/3): turn the sensor onto "
                    "every side, not about one axis",
                    rec.path, spread)};
  }
  if (spread < 0.1) {
    out.warnings.push_back(
        fmt::format("the still poses are poorly spread over the sphere (spread {:.3f} of an "
                    "ideal 1/3): some axes are weakly determined",
                    spread));
  }
  if (out.poses.size() < 2 * o.min_poses) {
    out.warnings.push_back(
        fmt::format("only {} still poses: the gyroscope rests on {} turns; 30-40 poses about "
                    "varied axes determine it better",
                    out.poses.size(), out.poses.size() - 1));
  }
  out.accelerometer = std::move(*best);
  out.accelerometer.method = "imu";
  out.accelerometer.options["static_threshold"] = fmt::format("{}", out.threshold_factor);

  return strictest;
}

// 3. The gyroscope from the turns between consecutive poses (and revolutions of a known angle).
Status calibrate_gyroscope(const io::Recording& rec, const ImuOptions& o, const std::vector<StaticInterval>& strictest,
                           ImuCalibration& out) {
  const Eigen::Matrix3Xd& acc = rec[Sensor::accelerometer];
  const Eigen::Matrix3Xd& gyr = rec[Sensor::gyroscope];
  const std::size_t n_init = out.initial.second - out.initial.first;
  const std::vector<double> t = seconds(rec);
  GyroRotationOptions go;
  go.bias = mean_of(gyr, out.initial.first, out.initial.second);
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  for (std::size_t i = out.initial.first; i < out.initial.second; ++i) {
    var += (gyr.col(static_cast<Eigen::Index>(i)) - go.bias).cwiseAbs2();
  }
  go.bias_std = (var / static_cast<double>(n_init - 1) / static_cast<double>(n_init)).cwiseSqrt();
  // The turns run between the poses' quiet cores: a looser threshold's interval reaches
  // into the slow start of a turn, where gravity has moved a degree or two but the pose
  // mean has not (measured: misfit 0.0092 rad at 20x against 0.00046 at 2x, the noise).
  std::vector<std::pair<std::size_t, std::size_t>> cores;
  for (const StaticInterval& pose : out.poses) {
    std::pair<std::size_t, std::size_t> core{pose.begin, pose.end};
    std::size_t overlap = 0;
    for (const StaticInterval& q : strictest) {
      const std::size_t b = std::max(q.begin, pose.begin), e = std::min(q.end, pose.end);
      if (e > b && e - b > overlap) overlap = e - b, core = {b, e};
    }
    cores.push_back(core);
  }
  std::vector<PoseTurn> turns;
  for (std::size_t k = 0; k + 1 < cores.size(); ++k) {
    const auto up = [&](std::size_t j) {
      return out.accelerometer.apply(mean_of(acc, cores[j].first, cores[j].second)).normalized().eval();
    };
    turns.push_back({cores[k].second - 1, cores[k + 1].first, up(k), up(k + 1)});
  }
  if (o.turn_angle_deg) {
    auto known = known_angle_turns(rec, o, out, go, t, turns);
    if (!known) return known.error();
    go.known_turns = std::move(known->first);
    out.warnings.insert(out.warnings.end(), known->second.begin(), known->second.end());
  }
  auto gyro = fit_gyro_rotations(gyr, t, turns, go);
  if (!gyro) return gyro.error();
  out.gyroscope = std::move(*gyro);
  out.gyroscope.method = "imu";
  out.gyroscope.samples = rec.size();
  // Fast turns: the integration's error grows with the angle turned per sample.
  double per_sample = 0;
  for (const auto& turn : turns) {
    for (std::size_t i = turn.first; i < turn.last; ++i) {
      per_sample =
          std::max(per_sample, out.gyroscope.apply(gyr.col(static_cast<Eigen::Index>(i))).norm() * (t[i + 1] - t[i]));
    }
  }
  if (per_sample > 0.1) {
    out.warnings.push_back(
        fmt::format("the turns reach {:.1f} deg per sample: too fast for the sample rate (the "
                    "integration needs well under 5.7); turn slower or sample faster",
                    per_sample * 180 / M_PI));
  }

  return Ok{};
}

// 4. The magnetometer, rotated into the accelerometer's frame. Recorded apart, it is
// fitted on its own samples (interpolated ones would overstate their number and
// understate their noise) and averaged over each pose's time.
Status rotate_magnetometer(const io::Recording& rec, const io::Recording& mag_rec, Calibration fitted,
                           ImuCalibration& out) {
  const std::vector<Eigen::Vector3d> acc_means = interval_means(out.poses, Sensor::accelerometer);
  const Eigen::Matrix3Xd& mag = mag_rec[Sensor::magnetometer];
  const auto pose_samples = [&](const StaticInterval& p) -> std::pair<std::size_t, std::size_t> {
    if (&mag_rec == &rec) return {p.begin, p.end};
    const auto& stamps = mag_rec.t_ns;
    const auto from = std::lower_bound(stamps.begin(), stamps.end(), rec.t_ns[p.begin]);
    const auto to = std::upper_bound(from, stamps.end(), rec.t_ns[p.end - 1]);
    return {static_cast<std::size_t>(from - stamps.begin()), static_cast<std::size_t>(to - stamps.begin())};
  };
  std::vector<Eigen::Vector3d> up, field;
  for (std::size_t k = 0; k < out.poses.size(); ++k) {
    const auto [begin, end] = pose_samples(out.poses[k]);
    if (end <= begin) continue;  // the magnetometer did not record this pose
    up.push_back(out.accelerometer.apply(acc_means[k]).normalized());
    field.push_back(fitted.apply(mean_of(mag, begin, end)).normalized());
  }
  auto alignment = align_magnetometer(up, field);
  if (!alignment) return alignment.error();
  const Eigen::Matrix3d& R = alignment->R;
  if (fitted.A_std) {
    // The rotated A's standard errors, the entries taken as independent and the
    // rotation's uncertainty added (small-angle: dA = [dtheta]x R A).
    const Eigen::Matrix3d var_A = fitted.A_std->cwiseAbs2();
    const Eigen::Matrix3d RA = R * fitted.A;
    const Eigen::Vector3d var_theta = (alignment->rotation_std_deg * M_PI / 180).cwiseAbs2();
    Eigen::Matrix3d v = R.cwiseAbs2() * var_A;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        // ([theta]x RA)_rc = theta_{r+1} RA_{r+2,c} - theta_{r+2} RA_{r+1,c}
        const int r1 = (r + 1) % 3, r2 = (r + 2) % 3;
        v(r, c) += var_theta[r1] * RA(r2, c) * RA(r2, c) + var_theta[r2] * RA(r1, c) * RA(r1, c);
      }
    }
    fitted.A_std = v.cwiseSqrt();
  }
  fitted.A = R * fitted.A;
  fitted.method = "imu";
  fitted.options["dip_deg"] = fmt::format("{:.4f}", alignment->dip_deg);
  out.magnetometer = std::move(fitted);
  out.alignment = *alignment;
  return Ok{};
}

}  // namespace

Status ImuOptions::validate() const {
  if (auto s = detail::check_gravity(gravity); !s) return s;
  if (!(init_static_s >= 0) || !std::isfinite(init_static_s)) {
    return Error{fmt::format("initial still time {} s: expected >= 0 (0: detected)", init_static_s)};
  }
  if (threshold_factors.empty()) return Error{"no threshold factors to sweep: give at least one"};
  for (double f : threshold_factors) {
    if (!(f > 1) || !std::isfinite(f)) return Error{fmt::format("threshold factor {}: expected > 1", f)};
  }
  if (min_poses < 1) return Error{"0 still poses at least: expected >= 1"};
  if (turn_angle_deg && (!(std::abs(*turn_angle_deg) >= 30.0) || !std::isfinite(*turn_angle_deg))) {
    return Error{fmt::format("turn angle {:g} deg: expected a known angle of at least 30 deg (a revolution: 360)",
                             *turn_angle_deg)};
  }
  if (!(turn_angle_std_deg > 0) || !std::isfinite(turn_angle_std_deg)) {
    return Error{fmt::format("turn angle standard deviation {} deg: expected > 0", turn_angle_std_deg)};
  }
  if (auto valid = still.validate(); !valid) return valid;
  return magnetometer.validate();
}

Expected<ImuCalibration> calibrate_imu(const io::Recording& rec, const ImuOptions& o,
                                       const io::Recording* magnetometer) {
  if (auto valid = o.validate(); !valid) return valid.error();
  if (!rec.has(Sensor::accelerometer) || !rec.has(Sensor::gyroscope)) {
    return Error{fmt::format("{}: an IMU calibration needs accelerometer and gyroscope columns", rec.path)};
  }
  if (o.magnetometer.planar) {
    return (Message{} << "the IMU's poses turn the sensor every way: the planar magnetometer model is for turns "
                         "about one axis ("
                      << mention("MagCalibratorOptions::planar", "alone",
                                 "a MagCalibrator of the magnetometer alone, MagCalibratorOptions::planar = true")
                      << ")")
        .error(ErrorCode::invalid_option);
  }
  if (magnetometer) {
    if (!magnetometer->has(Sensor::magnetometer)) {
      return Error{fmt::format("{}: no magnetometer columns", magnetometer->path)};
    }
    if (rec.has(Sensor::magnetometer)) {
      return Error{fmt::format("{}: the magnetometer is in {} as well", magnetometer->path, rec.path)};
    }
    if (magnetometer->t_ns.empty() || rec.t_ns.empty()) {
      return Error{fmt::format("{}: a magnetometer recorded apart needs timestamps, and so does {}", magnetometer->path,
                               rec.path)};
    }
  }
  if (rec.t_ns.empty() && !(rec.rate_hz > 0)) {
    return io::no_sample_rate(rec.path, ": the turns must be integrated in time");
  }
  const Eigen::Matrix3Xd& acc = rec[Sensor::accelerometer];
  const Eigen::Matrix3Xd& gyr = rec[Sensor::gyroscope];
  if (const auto s = saturation(gyr)) {
    const auto [axis, value] = *s;
    return Error{
        fmt::format("{}: the gyroscope saturates (axis {} held at {:g} for 3 samples or more): the turns were "
                    "too fast for its range; turn slower or choose a larger range",
                    rec.path, "xyz"[axis], value)};
  }
  ImuCalibration out;
  if (const auto s = saturation(acc)) {
    const auto [axis, value] = *s;
    out.warnings.push_back(
        fmt::format("the accelerometer reaches its limit on axis {} ({:g}): poses at the limit are "
                    "biased; jerky handling?",
                    "xyz"[axis], value));
  }

  // The magnetometer's own fit needs nothing of the rest until its alignment (step 4): on
  // the other core meanwhile. (A jthread: joined on every way out.)
  const io::Recording* mag_rec = magnetometer ? magnetometer : rec.has(Sensor::magnetometer) ? &rec : nullptr;
  std::optional<Expected<Calibration>> mag_fit;
  std::jthread mag_thread;
  if (mag_rec) {
    mag_thread = std::jthread([&] {
      MagCalibrator calibrator(o.magnetometer);
      calibrator.add((*mag_rec)[Sensor::magnetometer]);
      mag_fit = calibrator.finish();
    });
  }

  if (auto s = find_initial_still(rec, o, out); !s) return s.error();
  auto strictest = sweep_thresholds(rec, o, out);
  if (!strictest) return strictest.error();
  if (auto s = calibrate_gyroscope(rec, o, *strictest, out); !s) return s.error();
  if (mag_rec) {
    mag_thread.join();
    if (!*mag_fit) return mag_fit->error().prefixed("magnetometer: ");
    if (auto s = rotate_magnetometer(rec, *mag_rec, std::move(**mag_fit), out); !s) return s.error();
  }
  return out;
}

}  // namespace triax
