// What a CAL.json does to one sensor's raw reading: the thermal correction, where the file has
// one and the sample a temperature, then A and b (see core/thermal.hpp for the order):
//
//   x_hat = A (x_m - correction(T) - b)
//
// `apply`, `evaluate` and the Python module all calibrate through it.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "triax/io/calibration_json.hpp"

namespace triax::io {

class SensorCorrection {
 public:
  SensorCorrection(const CalibrationFile& file, Sensor sensor);

  bool has_static() const { return static_.has_value(); }
  bool has_thermal() const { return thermal_.has_value(); }
  bool empty() const { return !static_ && !thermal_; }

  // `temperature` is ignored without a thermal calibration; without a temperature the thermal
  // correction is left out.
  Eigen::Vector3d operator()(const Eigen::Vector3d& raw, std::optional<double> temperature) const;

 private:
  std::optional<Calibration> static_;
  std::optional<ThermalCalibration> thermal_;
};

}  // namespace triax::io
