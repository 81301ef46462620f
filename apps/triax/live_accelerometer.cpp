// triax live's accelerometer: every sample kept (a few minutes of poses are small), the still
// poses found and fitted on a copy, as `triax calibrate accel` finds and fits them.
#include <fmt/format.h>

#include <cmath>

#include "cli_common.hpp"
#include "live_sensor.hpp"
#include "triax/fit/accel_determination.hpp"
#include "triax/io/median_step.hpp"
#include "triax/quality/coverage.hpp"
#include "triax/static/pose_axes.hpp"

namespace triax::cli {
namespace {

std::vector<Eigen::Vector3d> pose_means(const std::optional<StaticDetection>& detection) {
  return detection ? interval_means(detection->intervals, Sensor::accelerometer) : std::vector<Eigen::Vector3d>{};
}

// The faces the poses have up, in words: "+x, -x, +z (none with +y, -y, -z up)".
std::string faces_text(const std::vector<Eigen::Vector3d>& means) {
  if (means.empty()) return "none yet";
  const AxisAssignment axes = assign_axes(means);
  std::vector<std::string> up;
  for (int d = 0; d < 6; ++d) {
    if (axes.count[static_cast<std::size_t>(d)] > 0) up.emplace_back(axis_name(d));
  }
  const std::string missing = axes.missing();
  return fmt::format("{}{}", fmt::join(up, ", "), missing.empty() ? "" : fmt::format(" (none with {} up)", missing));
}

class LiveAccelerometer final : public LiveSensor {
 public:
  explicit LiveAccelerometer(const LiveAccelSetup& setup)
      : setup_(setup), to_ns_(io::nanoseconds_per(setup.time_unit)), history_(setup.limits.settle_share) {}

  Sensor sensor() const override { return Sensor::accelerometer; }
  io::TextRowOptions row_options(const std::string& columns) const override {
    return {setup_.name, columns, Sensor::accelerometer, {}, true, io::time_limit(setup_.time_unit)};
  }
  Status add(const io::TextRowReader& rows) override {
    if (!rows.has_time() && !(setup_.rate_hz > 0)) {
      return Error{
          fmt::format("{}: the rows have no time column ({}), and the still poses need the sample rate: "
                      "give --rate HZ, or name the time column with --columns t=N",
                      setup_.name, fmt::join(rows.format().names, ", "))};
    }
    if (rows.has_time()) t_ns_.push_back(std::llround(rows.time() * to_ns_));
    const Eigen::Vector3d& a = rows.row();
    x_.insert(x_.end(), {a.x(), a.y(), a.z()});
    return Ok{};
  }
  std::size_t seen() const override { return x_.size() / 3; }

  std::future<LiveFit> start_fit() override {
    return std::async(std::launch::async, [rec = recording(setup_.name), options = setup_.calibrate]() {
      LiveFit fit;
      if (!rec) {
        fit.run = rec.error();
        return fit;
      }
      auto detection = detect_static(*rec, still_options_for(Sensor::accelerometer, options.still));
      if (detection) fit.detection = std::move(*detection);
      fit.run = calibrate(*rec, Sensor::accelerometer, options);
      return fit;
    });
  }

  Determination judge(const LiveFit& fit) override {
    detection_ = fit.detection;
    const auto means = pose_means(detection_);
    auto d = judge_accel_determination(fit.run, means, history_, setup_.limits);
    if (fit.run) history_.add(means.size(), fit.run->calibration);
    return d;
  }

  void describe(LiveState& state, bool with_cloud) override {
    const auto means = pose_means(detection_);
    const Calibration* fit = state.run && *state.run ? &(*state.run)->calibration : nullptr;
    Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(means.size()));
    for (std::size_t i = 0; i < means.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = means[i];
    Eigen::Matrix3Xd directions = m;
    for (Eigen::Index i = 0; i < m.cols(); ++i) {
      const Eigen::Vector3d v = fit ? fit->apply(m.col(i)) : Eigen::Vector3d(m.col(i) - centre(m));
      directions.col(i) = v.norm() > 0 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::Zero();
    }
    state.coverage = coverage_of_directions(directions);
    state.coverage_line = fmt::format(
        "{} still pose{}, faces up: {}; gravity's elevation in the sensor frame against "
        "its azimuth from +x:",
        means.size(), means.size() == 1 ? "" : "s", faces_text(means));
    state.cloud_of = "the still poses' gravity directions";
    state.first_advice = pose_advice(means);
    state.figures.clear();
    state.summary = fmt::format("{} still poses", means.size());
    if (fit) {
      const double tilt = predicted_tilt_error_deg(*fit);
      state.figures = {{"method", fit->method},
                       {"poses", fmt::format("{}", means.size())},
                       {"residual", fmt::format("{:.3g} % of g (RMS of 1 - |a|/g)", 100 * fit->stats.norm_rms_after)},
                       {"tilt error", fmt::format("{:.3g} deg (worst case, 1 sigma)", tilt)},
                       {"b", vector_text(fit->b)},
                       {"+-", fit->b_std ? vector_text(*fit->b_std) : std::string("?")}};
      state.summary += fmt::format(", method {}, tilt error {:.3g} deg", fit->method, tilt);
    }
    if (with_cloud) state.cloud = directions;
  }

  Expected<LiveResult> finish(const std::string& input) override {
    auto rec = recording(input);
    if (!rec) return rec.error();
    auto run = calibrate(*rec, Sensor::accelerometer, setup_.calibrate);
    if (!run) return Error{fmt::format("{}: {}", input, run.error().message)};
    Calibration& cal = run->calibration;
    cal.options["min_static_s"] = fmt::format("{}", setup_.calibrate.still.min_static_s);
    cal.options["static_threshold"] = fmt::format("{}", setup_.calibrate.still.threshold_factor);
    if (auto finite = check_finite(cal); !finite) return finite.error();
    Determination judgement = judge_accel_determination(*run, pose_means(run->detection), history_, setup_.limits);
    return single_sensor_result(std::move(*run), input, setup_.raw_unit, std::move(judgement));
  }

 private:
  static Eigen::Vector3d centre(const Eigen::Matrix3Xd& m) {
    return (m.rowwise().minCoeff() + m.rowwise().maxCoeff()) / 2;
  }
  // The samples so far as the file reader gives them from the saved rows.
  Expected<io::Recording> recording(const std::string& path) const {
    io::Recording rec;
    rec.path = path;
    rec.t_ns = t_ns_;
    rec.sensors[static_cast<int>(Sensor::accelerometer)] =
        Eigen::Map<const Eigen::Matrix3Xd>(x_.data(), 3, static_cast<Eigen::Index>(x_.size() / 3));
    if (rec.t_ns.empty()) {
      rec.rate_hz = setup_.rate_hz;
    } else if (rec.t_ns.size() >= 2) {
      io::MedianStep steps;
      for (std::int64_t t : rec.t_ns) steps.add(t);
      auto rate = io::rate_from_steps(steps, path);
      if (!rate) return rate.error();
      rec.rate_hz = *rate;
    }
    return rec;
  }

  LiveAccelSetup setup_;
  double to_ns_;
  std::vector<std::int64_t> t_ns_;
  std::vector<double> x_;  // x y z per sample
  FitHistory history_;
  std::optional<StaticDetection> detection_;  // of the latest fit
};

}  // namespace

std::unique_ptr<LiveSensor> live_accelerometer(const LiveAccelSetup& setup) {
  return std::make_unique<LiveAccelerometer>(setup);
}

}  // namespace triax::cli
