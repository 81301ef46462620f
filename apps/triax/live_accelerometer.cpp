// triax live's accelerometer: every row kept, the still poses found and fitted on a copy, as
// `triax calibrate accel` finds and fits them.
#include <fmt/format.h>

#include "live_poses.hpp"
#include "live_sensor.hpp"
#include "triax/fit/accel_determination.hpp"

namespace triax::cli {
namespace {

class LiveAccelerometer final : public LiveSensor {
 public:
  explicit LiveAccelerometer(const LiveAccelSetup& setup)
      : setup_(setup),
        rows_(setup.name, {Sensor::accelerometer}, setup.time_unit, setup.rate_hz),
        history_(setup.limits.settle_share) {}

  Sensor sensor() const override { return Sensor::accelerometer; }
  io::TextRowOptions row_options(const std::string& columns) const override {
    return {setup_.name, columns, Sensor::accelerometer, {}, true, io::time_limit(setup_.time_unit)};
  }
  Status add(const io::TextRowReader& rows) override { return rows_.add(rows); }
  std::size_t seen() const override { return rows_.size(); }

  std::future<LiveFit> start_fit() override {
    return std::async(std::launch::async, [rec = rows_.recording(setup_.name), options = setup_.calibrate]() {
      LiveFit fit;
      if (!rec) {
        fit.run = rec.error();
        return fit;
      }
      fit.run = calibrate(*rec, Sensor::accelerometer, options);
      if (fit.run) {
        fit.detection = fit.run->detection;
      } else if (auto detection = detect_static(*rec, still_options_for(Sensor::accelerometer, options.still))) {
        // The poses so far all the same, found as calibrate finds them.
        fit.detection = std::move(*detection);
      }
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
    const Calibration* fit = state.run && *state.run ? &(*state.run)->calibration : nullptr;
    describe_poses(state, pose_means(detection_), fit, with_cloud);
  }

  Expected<LiveResult> finish(const std::string& input) override {
    auto rec = rows_.recording(input);
    if (!rec) return rec.error();
    auto run = calibrate(*rec, Sensor::accelerometer, setup_.calibrate);
    if (!run) return run.error().prefixed(input + ": ");
    Calibration& cal = run->calibration;
    cal.options["min_static_s"] = fmt::format("{}", setup_.calibrate.still.min_static_s);
    cal.options["static_threshold"] = fmt::format("{}", setup_.calibrate.still.threshold_factor);
    if (auto finite = check_finite(cal); !finite) return finite.error();
    Determination judgement = judge_accel_determination(*run, pose_means(run->detection), history_, setup_.limits);
    return single_sensor_result(std::move(*run), input, setup_.raw_unit, std::move(judgement));
  }

 private:
  LiveAccelSetup setup_;
  PoseRows rows_;
  FitHistory history_;
  std::optional<StaticDetection> detection_;  // of the latest fit
};

}  // namespace

std::unique_ptr<LiveSensor> live_accelerometer(const LiveAccelSetup& setup) {
  return std::make_unique<LiveAccelerometer>(setup);
}

}  // namespace triax::cli
