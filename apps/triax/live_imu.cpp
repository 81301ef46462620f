// triax live's IMU: every row's accelerometer and gyroscope kept, calibrate_imu on a copy (the
// initial still period, the poses, the turns between them), as `triax calibrate imu` runs it.
#include <fmt/format.h>

#include "cli_common.hpp"
#include "live_poses.hpp"
#include "live_sensor.hpp"
#include "triax/fit/imu_determination.hpp"

namespace triax::cli {
namespace {

class LiveImu final : public LiveSensor {
 public:
  explicit LiveImu(const LiveImuSetup& setup)
      : setup_(setup),
        rows_(setup.name, {Sensor::accelerometer, Sensor::gyroscope}, setup.time_unit, setup.rate_hz),
        history_(setup.limits.settle_share) {}

  Sensor sensor() const override { return Sensor::accelerometer; }
  io::TextRowOptions row_options(const std::string& columns) const override {
    return {setup_.name, columns, Sensor::accelerometer, {Sensor::gyroscope}, true, io::time_limit(setup_.time_unit)};
  }
  Status add(const io::TextRowReader& rows) override { return rows_.add(rows); }
  std::size_t seen() const override { return rows_.size(); }

  std::future<LiveFit> start_fit() override {
    return std::async(std::launch::async, [rec = rows_.recording(setup_.name), options = setup_.options]() {
      LiveFit fit;
      if (!rec) {
        fit.run = rec.error();
        return fit;
      }
      auto imu = calibrate_imu(*rec, options);
      if (imu) {
        fit.detection = StaticDetection{};
        fit.detection->intervals = imu->poses;
        fit.run = CalibrationRun{imu->accelerometer, std::nullopt, ""};
        fit.imu = std::move(*imu);
        return fit;
      }
      // The poses so far all the same, as the still detector finds them by default.
      fit.run = imu.error();
      if (auto detection = detect_static(*rec, options.still)) fit.detection = std::move(*detection);
      return fit;
    });
  }

  Determination judge(const LiveFit& fit) override {
    detection_ = fit.detection;
    gyroscope_ = fit.imu ? std::optional<Calibration>(fit.imu->gyroscope) : std::nullopt;
    const auto means = pose_means(detection_);
    const Expected<ImuCalibration> imu =
        fit.imu ? Expected<ImuCalibration>(*fit.imu) : Expected<ImuCalibration>(fit.run.error());
    auto d = judge_imu_determination(imu, means, history_, setup_.limits);
    if (fit.imu) history_.add(means.size(), fit.imu->accelerometer);
    return d;
  }

  void describe(LiveState& state, bool with_cloud) override {
    const Calibration* fit = state.run && *state.run ? &(*state.run)->calibration : nullptr;
    describe_poses(state, pose_means(detection_), fit, with_cloud);
    if (fit && gyroscope_) {
      const double rate = predicted_rate_error(*gyroscope_);
      state.figures.emplace_back("gyroscope rate error",
                                 fmt::format("{:.3g} % (about its {} axis, 1 sigma)", 100 * rate,
                                             static_cast<char>('x' + worst_rate_axis(*gyroscope_))));
      state.figures.emplace_back("gyroscope b", vector_text(gyroscope_->b));
      state.summary += fmt::format(", gyroscope rate error {:.3g} %", 100 * rate);
    }
  }

  Expected<LiveResult> finish(const std::string& input) override {
    auto rec = rows_.recording(input);
    if (!rec) return rec.error();
    auto cal = calibrate_imu(*rec, setup_.options);
    if (!cal) return cal.error();
    ImuRequest request = setup_.request;
    request.input = input;
    ImuRecording loaded;
    loaded.imu = std::move(*rec);
    const std::vector<Eigen::Vector3d> means = interval_means(cal->poses, Sensor::accelerometer);
    LiveResult result;
    result.judgement = judge_imu_determination(*cal, means, history_, setup_.limits);
    auto built = imu_calibration_file(request, loaded, *cal, {});
    result.file = std::move(built.file);
    result.recording = std::move(built.recording);
    result.print_summary = [cal = std::move(*cal), rec = std::move(loaded.imu), source = built.source] {
      print_imu_calibration(cal, rec, source);
      for (const auto& w : cal.warnings) warn(w);
    };
    return result;
  }

 private:
  LiveImuSetup setup_;
  PoseRows rows_;
  FitHistory history_;
  std::optional<StaticDetection> detection_;  // of the latest fit
  std::optional<Calibration> gyroscope_;      // of the latest fit, when it calibrated
};

}  // namespace

std::unique_ptr<LiveSensor> live_imu(const LiveImuSetup& setup) { return std::make_unique<LiveImu>(setup); }

}  // namespace triax::cli
