// The three triaxial sensors triax calibrates, with one spelling shared by the CLI,
// the JSON files and the library.
#pragma once

#include <optional>
#include <string_view>

namespace triax {

enum class Sensor { accelerometer, gyroscope, magnetometer };

inline constexpr Sensor kAllSensors[] = {Sensor::accelerometer, Sensor::gyroscope, Sensor::magnetometer};

// "accelerometer", "gyroscope", "magnetometer": the JSON object names.
std::string_view to_string(Sensor sensor);
// Accepts the JSON names and the short forms "accel"/"acc", "gyro"/"gyr", "mag".
std::optional<Sensor> sensor_from_string(std::string_view name);
// "a", "g", "m": the prefix of the short column names (ax, gy, mz).
char column_prefix(Sensor sensor);

}  // namespace triax
