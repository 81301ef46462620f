// triax live's magnetometer: MagCalibrator fed as rows arrive, its whole fit on a copy.
#include <fmt/format.h>

#include "cli_common.hpp"
#include "live_sensor.hpp"
#include "mag_flags.hpp"
#include "triax/fit/mag_calibrator.hpp"

namespace triax::cli {
namespace {

// Every k-th sample, at most 2000 of them (k doubles when they are full), for the cloud
// the served page draws.
class CloudSample {
 public:
  void add(const Eigen::Vector3d& x) {
    if (seen_++ % stride_ != 0) return;
    samples_.push_back(x);
    if (samples_.size() < kMost) return;
    for (std::size_t i = 0; i < samples_.size() / 2; ++i) samples_[i] = samples_[2 * i];
    samples_.resize(samples_.size() / 2);
    stride_ *= 2;
  }
  // Their directions under `fit`, or from their mean before there is one.
  Eigen::Matrix3Xd directions(const Calibration* fit) const {
    Eigen::Matrix3Xd d(3, static_cast<Eigen::Index>(samples_.size()));
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& x : samples_) mean += x / static_cast<double>(samples_.size());
    for (std::size_t i = 0; i < samples_.size(); ++i) {
      const Eigen::Vector3d v = fit ? fit->apply(samples_[i]) : Eigen::Vector3d(samples_[i] - mean);
      d.col(static_cast<Eigen::Index>(i)) = v.norm() > 0 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::Zero();
    }
    return d;
  }

 private:
  static constexpr std::size_t kMost = 2000;
  std::vector<Eigen::Vector3d> samples_;
  std::uint64_t seen_ = 0;
  std::uint64_t stride_ = 1;
};

class LiveMagnetometer final : public LiveSensor {
 public:
  explicit LiveMagnetometer(const LiveMagSetup& setup)
      : setup_(setup), calibrator_(setup.options), history_(setup.limits.settle_share) {}

  Sensor sensor() const override { return Sensor::magnetometer; }
  io::TextRowOptions row_options(const std::string& columns) const override {
    return {setup_.name, columns, Sensor::magnetometer};
  }
  Status add(const io::TextRowReader& rows) override {
    const Eigen::Vector3d& x = rows.row();
    block_.insert(block_.end(), {x.x(), x.y(), x.z()});
    cloud_.add(x);
    if (block_.size() >= 3 * 256) hand_over();
    return Ok{};
  }
  std::size_t seen() const override { return calibrator_.seen() + block_.size() / 3; }

  std::future<LiveFit> start_fit() override {
    hand_over();
    fitting_ = calibrator_.seen();
    return std::async(std::launch::async, [copy = calibrator_]() {
      LiveFit fit;
      auto cal = copy.finish();
      if (cal) {
        fit.run = CalibrationRun{std::move(*cal), std::nullopt, ""};
      } else {
        fit.run = cal.error();
      }
      return fit;
    });
  }

  Determination judge(const LiveFit& latest) override {
    const Expected<CalibrationRun>& run = latest.run;
    const Expected<Calibration> fit =
        run ? Expected<Calibration>(run->calibration) : Expected<Calibration>(run.error());
    auto d = judge_determination(fit, fitting_, history_, sphere(run ? &run->calibration : nullptr), setup_.limits);
    if (run) history_.add(fitting_, run->calibration);
    return d;
  }

  void describe(LiveState& state, bool with_cloud) override {
    hand_over();
    const Calibration* fit = state.run && *state.run ? &(*state.run)->calibration : nullptr;
    state.coverage = sphere(fit);
    state.coverage_line = fmt::format(
        "coverage {:.0f} % of the sphere ({}/80 cells); elevation of the field in the sensor frame "
        "against its azimuth from +x:",
        100 * state.coverage.share, state.coverage.covered_cells);
    state.cloud_of = "the field's directions";
    state.first_advice = state.coverage.missing.empty() ? "" : turn_advice(state.coverage.missing.front());
    state.figures.clear();
    state.summary.clear();
    if (fit && fit->magnetometer_quality) {
      const MagnetometerQuality& q = *fit->magnetometer_quality;
      state.figures = {{"model", std::string(to_string(q.model))},
                       {"residual", fmt::format("{:.3g} raw units", q.residual_sigma)},
                       {"heading error", fmt::format("{:.3g} deg (worst case, 1 sigma)", q.heading_error_deg)},
                       {"b", vector_text(fit->b)},
                       {"+-", fit->b_std ? vector_text(*fit->b_std) : std::string("?")}};
      state.summary = fmt::format("model {}, heading error {:.3g} deg", to_string(q.model), q.heading_error_deg);
    }
    if (with_cloud) state.cloud = cloud_.directions(fit);
  }

  Expected<LiveResult> finish(const std::string& input) override {
    hand_over();
    auto run = mag_calibration_run(calibrator_.finish(), input, setup_.fit);
    if (!run) return run.error();
    Determination judgement = judge_determination(run->calibration, calibrator_.seen(), history_,
                                                  calibrator_.coverage_under(run->calibration), setup_.limits);
    const std::string& field_source = setup_.field_source;
    if (!field_source.empty()) run->calibration.options["field_source"] = field_source;
    LiveResult result = single_sensor_result(std::move(*run), input, setup_.raw_unit, std::move(judgement));
    if (!field_source.empty()) {
      result.print_summary = [print = std::move(result.print_summary), field_source] {
        print();
        fmt::print(out_stream(), "  field from {}\n", field_source);
      };
    }
    return result;
  }

 private:
  void hand_over() {
    if (block_.empty()) return;
    calibrator_.add(Eigen::Map<const Eigen::Matrix3Xd>(block_.data(), 3, static_cast<Eigen::Index>(block_.size() / 3)));
    block_.clear();
  }
  // The sphere as the latest whole fit sees it (the directions it reports its coverage
  // from), or as the running li fit does before there is one.
  Coverage sphere(const Calibration* fit) const {
    return fit ? calibrator_.coverage_under(*fit) : calibrator_.running_coverage();
  }

  LiveMagSetup setup_;
  MagCalibrator calibrator_;
  FitHistory history_;
  std::vector<double> block_;  // rows waiting for the calibrator, x y z each
  CloudSample cloud_;
  std::size_t fitting_ = 0;  // samples of the fit started last
};

}  // namespace

std::unique_ptr<LiveSensor> live_magnetometer(const LiveMagSetup& setup) {
  return std::make_unique<LiveMagnetometer>(setup);
}

}  // namespace triax::cli
