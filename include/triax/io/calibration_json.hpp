// CAL.json: the calibration file every command reads and writes.
//
//   { "triax_version": "0.1.0", "convention": "x_hat = A (x_m - b)",
//     "accelerometer": { "A": [[...],[...],[...]], "b": [...], "method": ..., ... },
//     "gyroscope": {...}, "magnetometer": {...} }
//
// A is stored row by row. Only the sensors calibrated are present.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"

namespace triax::io {

struct CalibrationFile {
  std::array<std::optional<Calibration>, 3> sensors;  // indexed by Sensor
  std::optional<Calibration>& operator[](Sensor s) { return sensors[static_cast<int>(s)]; }
  const std::optional<Calibration>& operator[](Sensor s) const { return sensors[static_cast<int>(s)]; }
};

std::string to_json(const CalibrationFile& file, int indent = 2);
Expected<CalibrationFile> calibration_from_json(const std::string& text, const std::string& path);
Expected<CalibrationFile> read_calibration(const std::string& path);
Status write_calibration(const std::string& path, const CalibrationFile& file);

}  // namespace triax::io
