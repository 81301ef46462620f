// What triax live keeps and shows of still poses (the accelerometer's session and the IMU's):
// every row, as the file reader would give it from the saved rows, and the poses' view.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "live_view.hpp"
#include "triax/core/expected.hpp"
#include "triax/io/recording.hpp"
#include "triax/io/text_rows.hpp"
#include "triax/static/static_detector.hpp"

namespace triax::cli {

// Every row kept (a few minutes at a few hundred hertz are a few MB): the time in ns as
// load_recording rounds it, and each sensor's x, y, z.
class PoseRows {
 public:
  PoseRows(std::string name, std::vector<Sensor> sensors, io::TimeUnit time_unit, double rate_hz);
  // An Error when the rows have neither a time column nor a rate.
  Status add(const io::TextRowReader& rows);
  std::size_t size() const { return x_.empty() ? 0 : x_.front().size() / 3; }
  // The rows as a recording named `path`, its rate from the median step as the reader's.
  Expected<io::Recording> recording(const std::string& path) const;

 private:
  std::string name_;
  std::vector<Sensor> sensors_;
  double to_ns_;
  double rate_hz_;
  std::vector<std::int64_t> t_ns_;
  std::vector<std::vector<double>> x_;  // per sensor: x y z per sample
};

std::vector<Eigen::Vector3d> pose_means(const std::optional<StaticDetection>& detection);

// The still poses in the view: their gravity directions on the map (under `accel` where there
// is a fit), the faces up, what to hold next, and the accelerometer's figures.
void describe_poses(LiveState& state, const std::vector<Eigen::Vector3d>& means, const Calibration* accel,
                    bool with_cloud);

}  // namespace triax::cli
