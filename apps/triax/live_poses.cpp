#include "live_poses.hpp"

#include <fmt/format.h>

#include <cmath>

#include "cli_common.hpp"
#include "triax/fit/accel_determination.hpp"
#include "triax/io/median_step.hpp"
#include "triax/quality/coverage.hpp"
#include "triax/static/pose_axes.hpp"

namespace triax::cli {
namespace {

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

}  // namespace

PoseRows::PoseRows(std::string name, std::vector<Sensor> sensors, io::TimeUnit time_unit, double rate_hz)
    : name_(std::move(name)),
      sensors_(std::move(sensors)),
      to_ns_(io::nanoseconds_per(time_unit)),
      rate_hz_(rate_hz),
      x_(sensors_.size()) {}

Status PoseRows::add(const io::TextRowReader& rows) {
  if (!rows.has_time() && !(rate_hz_ > 0)) {
    return Error{
        fmt::format("{}: the rows have no time column ({}), and the still poses need the sample rate: "
                    "give --rate HZ, or name the time column with --columns t=N",
                    name_, fmt::join(rows.format().names, ", "))};
  }
  if (rows.has_time()) t_ns_.push_back(std::llround(rows.time() * to_ns_));
  for (std::size_t k = 0; k < sensors_.size(); ++k) {
    const Eigen::Vector3d& v = rows.row(sensors_[k]);
    x_[k].insert(x_[k].end(), {v.x(), v.y(), v.z()});
  }
  return Ok{};
}

Expected<io::Recording> PoseRows::recording(const std::string& path) const {
  io::Recording rec;
  rec.path = path;
  rec.t_ns = t_ns_;
  for (std::size_t k = 0; k < sensors_.size(); ++k) {
    rec.sensors[sensors_[k]] =
        Eigen::Map<const Eigen::Matrix3Xd>(x_[k].data(), 3, static_cast<Eigen::Index>(x_[k].size() / 3));
  }
  if (rec.t_ns.empty()) {
    rec.rate_hz = rate_hz_;
  } else if (rec.t_ns.size() >= 2) {
    io::MedianStep steps;
    for (std::int64_t t : rec.t_ns) steps.add(t);
    auto rate = io::rate_from_steps(steps, path);
    if (!rate) return rate.error();
    rec.rate_hz = *rate;
  }
  return rec;
}

std::vector<Eigen::Vector3d> pose_means(const std::optional<StaticDetection>& detection) {
  return detection ? interval_means(detection->intervals, Sensor::accelerometer) : std::vector<Eigen::Vector3d>{};
}

void describe_poses(LiveState& state, const std::vector<Eigen::Vector3d>& means, const Calibration* accel,
                    bool with_cloud) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(means.size()));
  for (std::size_t i = 0; i < means.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = means[i];
  const Eigen::Vector3d centre =
      m.cols() > 0 ? Eigen::Vector3d((m.rowwise().minCoeff() + m.rowwise().maxCoeff()) / 2) : Eigen::Vector3d::Zero();
  Eigen::Matrix3Xd directions = m;
  for (Eigen::Index i = 0; i < m.cols(); ++i) {
    const Eigen::Vector3d v = accel ? accel->apply(m.col(i)) : Eigen::Vector3d(m.col(i) - centre);
    directions.col(i) = v.norm() > 0 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::Zero();
  }
  state.coverage = coverage_of_directions(directions);
  state.coverage_line =
      fmt::format("{} still pose{}, faces up: {}; gravity's elevation in the sensor frame against its azimuth from +x:",
                  means.size(), means.size() == 1 ? "" : "s", faces_text(means));
  state.cloud_of = "the still poses' gravity directions";
  state.first_advice = pose_advice(means);
  state.figures.clear();
  state.summary = fmt::format("{} still poses", means.size());
  if (accel) {
    const double tilt = predicted_tilt_error_deg(*accel);
    state.figures = {{"method", accel->method},
                     {"poses", fmt::format("{}", means.size())},
                     {"residual", fmt::format("{:.3g} % of g (RMS of 1 - |a|/g)", 100 * accel->stats.norm_rms_after)},
                     {"tilt error", fmt::format("{:.3g} deg (worst case, 1 sigma)", tilt)},
                     {"b", vector_text(accel->b)},
                     {"+-", accel->b_std ? vector_text(*accel->b_std) : std::string("?")}};
    state.summary += fmt::format(", method {}, tilt error {:.3g} deg", accel->method, tilt);
  }
  if (with_cloud) state.cloud = directions;
}

}  // namespace triax::cli
