#include "triax/fit/gyro_known_turns.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "triax/fit/calibrate.hpp"
#include "triax/fit/gyro_bias.hpp"
#include "triax/fit/six_position.hpp"

namespace triax {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

double angle_between_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) / kDeg;
}

// Radians per input unit of angle, where the unit says.
std::optional<double> radians_per(const std::string& unit) {
  if (unit == "rad/s") return 1.0;
  if (unit == "deg/s" || unit == "dps") return kDeg;
  return std::nullopt;
}

// The accelerometer's calibration that gives the turns' axes.
Calibration accelerometer_for(const io::Recording& rec, const std::vector<StaticInterval>& still,
                              const KnownTurnOptions& options, std::optional<Calibration>& fitted,
                              std::vector<std::string>& warnings) {
  if (options.accelerometer) return *options.accelerometer;
  const auto means = interval_means(still, Sensor::accelerometer);
  if (is_six_position(assign_axes(means))) {
    FitOptions fo;
    fo.reference = 1.0;
    fo.unit = "g";
    if (auto cal = fit_six_position(rec[Sensor::accelerometer], still, fo)) {
      fitted = *cal;
      return *cal;
    }
  }
  static constexpr const char* kRawAxes =
      "the still poses are not the six faces and no accelerometer calibration was given: the turns' axes are the "
      "raw accelerometer's directions, so the gyroscope's misalignment is the accelerometer's too";
  warnings.emplace_back(kRawAxes);
  Calibration raw;
  raw.sensor = Sensor::accelerometer;
  raw.method = "raw";
  return raw;
}

// Each axis's rate noise (standard deviation about the interval means), from the still samples.
Eigen::Vector3d rate_noise(const Eigen::Matrix3Xd& w, const std::vector<StaticInterval>& still) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const auto& iv : still) {
    const Eigen::Vector3d m = *iv.mean[Sensor::gyroscope];
    for (std::size_t i = iv.begin; i < iv.end; ++i) sum += (w.col(static_cast<Eigen::Index>(i)) - m).cwiseAbs2();
    n += iv.size() > 0 ? iv.size() - 1 : 0;
  }
  return (sum / static_cast<double>(std::max<std::size_t>(n, 1))).cwiseSqrt();
}

// The seconds each sample stands for: half the steps to its neighbours.
double sample_seconds(const io::Recording& rec, std::size_t i) {
  const std::size_t n = rec.size();
  if (rec.t_ns.empty()) return 1.0 / rec.rate_hz;
  const double before = i > 0 ? static_cast<double>(rec.t_ns[i] - rec.t_ns[i - 1]) : 0.0;
  const double after = i + 1 < n ? static_cast<double>(rec.t_ns[i + 1] - rec.t_ns[i]) : 0.0;
  const double both = (i > 0 ? 1 : 0) + (i + 1 < n ? 1 : 0);
  return (before + after) / std::max(both, 1.0) * 1e-9;
}

// sum (w_i - b) dt_i over samples [begin, end).
Eigen::Vector3d integrated_rate(const io::Recording& rec, const Eigen::Vector3d& bias, std::size_t begin,
                                std::size_t end) {
  const Eigen::Matrix3Xd& w = rec[Sensor::gyroscope];
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = begin; i < end; ++i)
    sum += (w.col(static_cast<Eigen::Index>(i)) - bias) * sample_seconds(rec, i);
  return sum;
}

// A reading held at one extreme over several samples in a turn: the gyroscope clipped.
std::optional<int> saturated_axis(const Eigen::Matrix3Xd& w, std::size_t begin, std::size_t end) {
  for (int a = 0; a < 3; ++a) {
    const auto row = w.row(a).segment(static_cast<Eigen::Index>(begin), static_cast<Eigen::Index>(end - begin));
    for (const double extreme : {row.maxCoeff(), row.minCoeff()}) {
      if (extreme == 0.0) continue;
      int run = 0, longest = 0;
      for (Eigen::Index i = 0; i < row.size(); ++i) {
        run = row[i] == extreme ? run + 1 : 0;
        longest = std::max(longest, run);
      }
      if (longest >= 3) return a;
    }
  }
  return std::nullopt;
}

constexpr const char* kFaces[6] = {"x_p", "x_a", "y_p", "y_a", "z_p", "z_a"};
constexpr const char* kTurns[3] = {"x_rot", "y_rot", "z_rot"};

// The still faces and the turns an annotation names.
struct Annotated {
  std::vector<StaticInterval> faces;
  std::vector<std::pair<int, io::Section>> turns;  // axis, section
};

Expected<Annotated> read_sections(const io::Recording& rec, const std::vector<io::Section>& sections) {
  Annotated out;
  const std::size_t n = rec.size();
  auto find = [&](const char* name) -> const io::Section* {
    for (const auto& s : sections) {
      if (s.name == name) return &s;
    }
    return nullptr;
  };
  for (const auto& s : sections) {
    const bool known = std::any_of(std::begin(kFaces), std::end(kFaces), [&](const char* f) { return s.name == f; }) ||
                       std::any_of(std::begin(kTurns), std::end(kTurns), [&](const char* t) { return s.name == t; });
    if (!known) {
      return Error{
          fmt::format("section \"{}\": expected imucal's names, x_p, x_a, y_p, y_a, z_p, z_a (still faces) "
                      "and x_rot, y_rot, z_rot (the turns)",
                      s.name)};
    }
    if (s.end > n || s.begin >= s.end) {
      return Error{
          fmt::format("section \"{}\" (rows {}-{}) is not within the recording's {} rows", s.name, s.begin, s.end, n)};
    }
  }
  for (const char* face : kFaces) {
    const io::Section* s = find(face);
    if (s == nullptr) return Error{fmt::format("no section {}: the six still faces give the bias and the axes", face)};
    StaticInterval iv;
    iv.begin = s->begin;
    iv.end = s->end;
    for (Sensor sensor : {Sensor::accelerometer, Sensor::gyroscope}) {
      iv.mean[sensor] = interval_mean(rec[sensor], iv.begin, iv.end);
    }
    out.faces.push_back(iv);
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (const io::Section* s = find(kTurns[axis])) out.turns.emplace_back(axis, *s);
  }
  return out;
}

// The accelerometer's axis nearest a direction, signed.
Eigen::Vector3d ideal_axis(const Eigen::Vector3d& e) {
  Eigen::Index k = 0;
  e.cwiseAbs().maxCoeff(&k);
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  out[k] = e[k] < 0 ? -1.0 : 1.0;
  return out;
}

std::string axis_name(const Eigen::Vector3d& e) {
  Eigen::Index k = 0;
  e.cwiseAbs().maxCoeff(&k);
  return fmt::format("{}{}", e[k] < 0 ? "-" : "+", "xyz"[k]);
}

}  // namespace

std::vector<KnownTurn> find_vertical_turns(const io::Recording& rec, const std::vector<StaticInterval>& still,
                                           const Calibration& accel, const Eigen::Vector3d& bias,
                                           double same_pose_deg) {
  std::vector<Eigen::Vector3d> up;
  for (const auto& iv : still) up.push_back(accel.apply(*iv.mean[Sensor::accelerometer]));
  std::vector<KnownTurn> turns;
  for (std::size_t first = 0; first < still.size();) {
    std::size_t last = first;
    while (last + 1 < still.size() && angle_between_deg(up[first], up[last + 1]) < same_pose_deg) ++last;
    if (last > first) {
      KnownTurn t;
      t.begin = still[first].end;
      t.end = still[last].begin;
      t.steps = last - first;
      t.begin_s = rec.time_s(t.begin);
      t.end_s = rec.time_s(t.end);
      Eigen::Vector3d mean_up = Eigen::Vector3d::Zero();
      for (std::size_t k = first; k <= last; ++k) mean_up += up[k].normalized();
      t.axis = mean_up.normalized();
      t.integral = integrated_rate(rec, bias, t.begin, t.end);
      turns.push_back(t);
    }
    first = last + 1;
  }
  return turns;
}

Status KnownTurnOptions::validate() const {
  if (!(std::abs(angle_deg) >= 30.0) || !std::isfinite(angle_deg)) {
    return Error{
        fmt::format("turn angle {:g} deg: expected a known angle of at least 30 deg (a revolution: 360)", angle_deg)};
  }
  if (!(angle_std_deg > 0) || !std::isfinite(angle_std_deg)) {
    return Error{fmt::format("turn angle standard deviation {} deg: expected > 0", angle_std_deg)};
  }
  if (!(same_pose_deg > 0 && same_pose_deg < 90)) {
    return Error{fmt::format("same-pose angle {} deg: expected between 0 and 90", same_pose_deg)};
  }
  if (!radians_per(unit)) return Error{fmt::format("unit \"{}\": the turns give A in rad/s or deg/s", unit)};
  if (!(far_fraction > 0 && far_fraction <= 1)) {
    return Error{fmt::format("far fraction {}: expected a share of the turn in (0, 1]", far_fraction)};
  }
  if (!(max_axis_deg > 0 && max_axis_deg <= 90)) {
    return Error{fmt::format("largest axis angle {} deg: expected in (0, 90]", max_axis_deg)};
  }
  return still.validate();
}

Expected<KnownTurnCalibration> calibrate_gyro_known_turns(const io::Recording& rec, const KnownTurnOptions& options) {
  if (!rec.has(Sensor::gyroscope) || !rec.has(Sensor::accelerometer)) {
    return Error{"the turns of a known angle need the gyroscope and the accelerometer"};
  }
  if (auto valid = options.validate(); !valid) return valid.error();
  if (!(rec.rate_hz > 0)) {
    return (Message{} << "the turns are integrated over time: they need a time column or "
                      << mention("LoadOptions::rate_hz"))
        .error(ErrorCode::bad_input);
  }
  const double to_rad = *radians_per(options.unit);  // validate() checked it
  KnownTurnCalibration out;
  std::vector<std::string> warnings;
  std::optional<Annotated> annotated;
  if (!options.sections.empty()) {
    auto a = read_sections(rec, options.sections);
    if (!a) return a.error();
    annotated = std::move(*a);
    out.detection.intervals = annotated->faces;
    out.detection.noise_source = "sections";
  } else {
    auto detection = detect_static(rec, still_options_for(Sensor::gyroscope, options.still));
    if (!detection) return detection.error();
    out.detection = *detection;
  }
  const auto& still = out.detection.intervals;
  auto bias = fit_gyro_bias(rec[Sensor::gyroscope], still, options.unit);
  if (!bias) return bias.error();
  const Calibration accel = accelerometer_for(rec, still, options, out.accelerometer, warnings);
  std::vector<KnownTurn> turns;
  if (annotated) {
    // Each turn whole, about the up axis of its face (x_rot starts and ends on x_p).
    for (const auto& [axis, section] : annotated->turns) {
      KnownTurn t;
      t.begin = section.begin;
      t.end = section.end;
      t.steps = 1;
      t.begin_s = rec.time_s(t.begin);
      t.end_s = rec.time_s(t.end - 1);
      const auto& face = annotated->faces[static_cast<std::size_t>(2 * axis)];  // x_p, y_p, z_p
      t.axis = accel.apply(*face.mean[Sensor::accelerometer]).normalized();
      t.integral = integrated_rate(rec, bias->b, t.begin, t.end);
      turns.push_back(t);
    }
  } else {
    // Turns, not re-settles: a quarter of the largest at least.
    const std::vector<KnownTurn> found = find_vertical_turns(rec, still, accel, bias->b, options.same_pose_deg);
    double largest = 0;
    for (const auto& t : found) largest = std::max(largest, t.integral.norm());
    for (const auto& t : found) {
      if (t.integral.norm() >= 0.25 * largest) turns.push_back(t);
    }
  }
  if (options.ideal_axes) {
    for (auto& t : turns) t.axis = ideal_axis(t.axis);
  }
  // About one axis: the rate's integral along the vertical (the gyroscope's axes near the
  // accelerometer's, as the sense assumes too).
  for (const auto& t : turns) {
    const double off_deg = angle_between_deg(t.integral, t.integral.dot(t.axis) < 0 ? -t.axis : t.axis);
    if (off_deg > options.max_axis_deg) {
      return Error{fmt::format(
          "the turn at {:.1f}-{:.1f} s is not about the vertical: its rotation lies {:.0f} deg from it (at most "
          "{:g}): a turn that wobbles or tilts, or a gyroscope whose axes are not the accelerometer's",
          t.begin_s, t.end_s, off_deg, options.max_axis_deg)};
    }
  }
  for (const auto& t : turns) {
    if (auto a = saturated_axis(rec[Sensor::gyroscope], t.begin, t.end)) {
      return Error{fmt::format(
          "the turn at {:.1f}-{:.1f} s holds the gyroscope's {} axis at its extreme for several samples: saturated, "
          "so its angle is lost; turn more slowly or raise the gyroscope's range",
          t.begin_s, t.end_s, "xyz"[*a])};
    }
  }
  // Three independent axes at least.
  Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
  for (const auto& t : turns) spread += t.axis * t.axis.transpose();
  const double weakest = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(spread).eigenvalues()[0];
  if (turns.size() < 3 || weakest < 0.1) {
    std::string axes;
    for (const auto& t : turns) axes += (axes.empty() ? "" : ", ") + axis_name(t.axis);
    return Error{fmt::format(
        "found {} turns of a known angle (about {}): the gyroscope's full A needs turns about three independent "
        "axes, each a revolution with that axis up between still poses",
        turns.size(), axes.empty() ? "none" : axes)};
  }
  // The sense of each turn from the data; the stated magnitude.
  const double magnitude = std::abs(options.angle_deg) * kDeg;
  const double stated_sign = options.angle_deg < 0 ? -1.0 : 1.0;
  std::size_t against = 0;
  for (auto& t : turns) {
    const double sign = t.integral.dot(t.axis) < 0 ? -1.0 : 1.0;
    t.angle_rad = sign * magnitude;
    against += sign != stated_sign ? 1 : 0;
  }
  if (against == turns.size()) {
    warnings.push_back(fmt::format(
        "the turns ran the other way: they integrate to {:+g} deg about the up axis, not {:+g} deg as stated (the "
        "sense of a revolution seen from above); {:+g} deg is used",
        -options.angle_deg, options.angle_deg, -options.angle_deg));
  } else if (against > 0) {
    warnings.push_back(fmt::format("{} of {} turns ran against the stated sense ({:+g} deg); each is taken as it ran",
                                   against, turns.size(), options.angle_deg));
  }
  const auto input_rad = radians_per(options.input_unit);
  if (input_rad) {
    for (const auto& t : turns) {
      const double deg = t.integral.norm() * *input_rad / kDeg;
      if (std::abs(deg - magnitude / kDeg) > options.far_fraction * magnitude / kDeg) {
        return (Message{} << fmt::format("the turn at {:.1f}-{:.1f} s integrates to {:.0f} deg, not {:g} deg: a "
                                         "slow turn lost in the still detection, or the wrong ",
                                         t.begin_s, t.end_s, deg, std::abs(options.angle_deg))
                          << mention("KnownTurnOptions::angle_deg"))
            .error(ErrorCode::bad_input);
      }
    }
  }

  // A = Theta V^+, in the output unit (rad/s: the angle in radians).
  const auto K = static_cast<Eigen::Index>(turns.size());
  const double per_rad = 1.0 / to_rad;  // output units x s per radian
  Eigen::Matrix3Xd V(3, K), Theta(3, K);
  for (Eigen::Index k = 0; k < K; ++k) {
    V.col(k) = turns[static_cast<std::size_t>(k)].integral;
    Theta.col(k) = turns[static_cast<std::size_t>(k)].angle_rad * per_rad * turns[static_cast<std::size_t>(k)].axis;
  }
  const Eigen::Matrix3d VVt = V * V.transpose();
  const Eigen::Matrix3d VVt_inv = VVt.inverse();
  const Eigen::Matrix3Xd P = VVt_inv * V;  // column k: p_k, V^+ = P^T
  const Eigen::Matrix3d A = Theta * P.transpose();
  if (!(A.determinant() > 0) || !A.allFinite()) {
    return Error{
        "the turns give the gyroscope a mirrored A (det < 0): one of its axes is wired reversed against the "
        "accelerometer's, or the turns' senses are inconsistent"};
  }

  // Standard errors: rate noise over each turn, the bias's error times each turn's length,
  // the turns' end errors. dA/dv_kl = -A e_l p_k^T, dA/db_l = A e_l (sum_k T_k p_k)^T,
  // dA/dtheta_k = (e_k per_rad) p_k^T.
  const Eigen::Vector3d sigma_w = rate_noise(rec[Sensor::gyroscope], still);
  const Eigen::Vector3d b_std = bias->b_std.value_or(Eigen::Vector3d::Zero());
  const double dt = 1.0 / rec.rate_hz;
  Eigen::Matrix3d var = Eigen::Matrix3d::Zero();
  Eigen::Vector3d length_weighted = Eigen::Vector3d::Zero();
  for (Eigen::Index k = 0; k < K; ++k) {
    const auto& t = turns[static_cast<std::size_t>(k)];
    const double T = t.end_s - t.begin_s;
    length_weighted += T * P.col(k);
    for (int l = 0; l < 3; ++l) {
      const double v = sigma_w[l] * sigma_w[l] * T * dt;
      var += v * (A.col(l).cwiseAbs2() * P.col(k).cwiseAbs2().transpose());
    }
    const double s = options.angle_std_deg * kDeg * per_rad;
    var += s * s * (t.axis.cwiseAbs2() * P.col(k).cwiseAbs2().transpose());
  }
  for (int l = 0; l < 3; ++l) {
    var += b_std[l] * b_std[l] * (A.col(l).cwiseAbs2() * length_weighted.cwiseAbs2().transpose());
  }

  Calibration& cal = out.gyroscope;
  cal = *bias;
  cal.method = "known-turns";
  cal.A = A;
  cal.A_std = var.cwiseSqrt();
  cal.unit = options.unit;
  cal.intervals = still.size();
  cal.options["turn_angle_deg"] = fmt::format("{:g}", options.angle_deg);
  cal.options["turn_angle_std_deg"] = fmt::format("{:g}", options.angle_std_deg);
  cal.options["turns"] = fmt::format("{}", turns.size());
  for (auto& t : turns) t.fitted_angle_rad = t.axis.dot(A * t.integral) * to_rad;
  // More turns than unknowns per row: each turn's fitted angle checks the others.
  if (K > 3) {
    for (const auto& t : turns) {
      const double off_deg = (t.fitted_angle_rad - t.angle_rad) / kDeg;
      if (std::abs(off_deg) > 5 * std::max(options.angle_std_deg, 0.1)) {
        warnings.push_back(fmt::format("the turn at {:.1f}-{:.1f} s fits {:.1f} deg from its stated angle", t.begin_s,
                                       t.end_s, off_deg));
      }
    }
  }
  cal.warnings.insert(cal.warnings.end(), warnings.begin(), warnings.end());
  out.turns = std::move(turns);
  return out;
}

}  // namespace triax
