#include "triax/io/sensor_correction.hpp"

namespace triax::io {

SensorCorrection::SensorCorrection(const CalibrationFile& file, Sensor sensor)
    : static_(file[sensor]), thermal_(file.thermal[sensor]) {}

Eigen::Vector3d SensorCorrection::operator()(const Eigen::Vector3d& raw, std::optional<double> temperature) const {
  Eigen::Vector3d x = raw;
  if (thermal_ && temperature) {
    x -= thermal_->correction(*temperature, static_.has_value(), static_ ? static_->temperature : std::nullopt);
  }
  return static_ ? static_->apply(x) : x;
}

}  // namespace triax::io
