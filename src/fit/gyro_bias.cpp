#include "triax/fit/gyro_bias.hpp"

#include <fmt/format.h>

#include <cmath>

#include "triax/fit/accel_norm.hpp"

namespace triax {

Expected<Calibration> fit_gyro_bias(const Eigen::Matrix3Xd& gyro, const std::vector<StaticInterval>& intervals,
                                    const std::string& unit) {
  if (intervals.empty()) {
    return Error{"the gyroscope bias needs the unit to be still for a while; no still interval was found"};
  }
  const Eigen::Matrix3Xd still = still_samples(gyro, intervals);
  if (still.cols() < 2) return Error{"too few still gyroscope samples"};
  Calibration cal;
  cal.sensor = Sensor::gyroscope;
  cal.method = "bias";
  cal.centered = false;
  cal.reference = 0.0;
  cal.unit = unit;
  cal.b = still.rowwise().mean();
  const Eigen::Vector3d sd =
      ((still.colwise() - cal.b).array().square().rowwise().sum() / static_cast<double>(still.cols() - 1)).sqrt();
  cal.b_std = sd / std::sqrt(static_cast<double>(still.cols()));
  cal.A_std = Eigen::Matrix3d::Zero();
  cal.samples = static_cast<std::size_t>(still.cols());
  cal.intervals = intervals.size();
  // A bias that wanders between still intervals (temperature) is worth knowing about.
  double worst = 0;
  for (const auto& iv : intervals) {
    const Eigen::Vector3d m = *iv.mean[Sensor::gyroscope];
    const double k = std::sqrt(static_cast<double>(iv.size()));
    worst = std::max(worst, ((m - cal.b).cwiseAbs().array() / (sd.array() / k).max(1e-300)).maxCoeff());
  }
  if (intervals.size() > 1 && worst > 6.0) {
    cal.warnings.push_back(
        fmt::format("the gyroscope bias changes between still intervals (up to {:.1f} standard "
                    "errors): it drifts, e.g. with temperature",
                    worst));
  }
  return cal;
}

}  // namespace triax
