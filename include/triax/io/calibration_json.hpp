// CAL.json: the calibration file every command reads and writes.
//
//   { "triax_version": "0.1.0", "convention": "x_hat = A (x_m - b)",
//     "accelerometer": { "A": [[...],[...],[...]], "b": [...], "method": ..., ... },
//     "gyroscope": {...}, "magnetometer": {...},
//     "thermal": { "gyroscope": { "T_ref": 40, "coefficients": [[c0, c1, ...], [...], [...]], ... } } }
//
// A is stored row by row, the thermal coefficients axis by axis. Only what was calibrated is present.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/per_sensor.hpp"
#include "triax/core/thermal.hpp"

namespace triax::io {

// What `calibrate imu` adds beside the three sensors: how it read the recording.
struct ImuSummary {
  double initial_start_s = 0, initial_end_s = 0;  // the initial still period
  std::string initial_source;                     // "detected" or "given" (older files: "--init-static")
  double threshold_factor = 0;                    // the chosen multiple of the noise variance
  struct Trial {
    double factor = 0;
    std::size_t poses = 0;
    double residual = 0;
  };
  std::vector<Trial> sweep;
  std::vector<std::pair<double, double>> poses_s;  // start and end of each still pose used
  std::optional<double> dip_deg, dip_std_deg;
  std::optional<Eigen::Vector3d> mag_rotation_std_deg;
  std::vector<std::string> warnings;
};

struct CalibrationFile {
  PerSensor<std::optional<Calibration>> sensors;
  PerSensor<std::optional<ThermalCalibration>> thermal;  // "thermal": { "gyroscope": ... }
  std::optional<ImuSummary> imu;
  std::optional<Calibration>& operator[](Sensor s) { return sensors[s]; }
  const std::optional<Calibration>& operator[](Sensor s) const { return sensors[s]; }
};

std::string to_json(const CalibrationFile& file, int indent = 2);
Expected<CalibrationFile> calibration_from_json(const std::string& text, const std::string& path);
Expected<CalibrationFile> read_calibration(const std::string& path);
Status write_calibration(const std::string& path, const CalibrationFile& file);

}  // namespace triax::io
