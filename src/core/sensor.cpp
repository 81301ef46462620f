#include "triax/core/sensor.hpp"

#include <algorithm>
#include <cctype>
#include <string>

namespace triax {

std::string_view to_string(Sensor sensor) {
  switch (sensor) {
    case Sensor::accelerometer:
      return "accelerometer";
    case Sensor::gyroscope:
      return "gyroscope";
    case Sensor::magnetometer:
      return "magnetometer";
  }
  return "unknown";
}

std::optional<Sensor> sensor_from_string(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "accelerometer" || lower == "accel" || lower == "acc") return Sensor::accelerometer;
  if (lower == "gyroscope" || lower == "gyro" || lower == "gyr") return Sensor::gyroscope;
  if (lower == "magnetometer" || lower == "mag") return Sensor::magnetometer;
  return std::nullopt;
}

char column_prefix(Sensor sensor) {
  switch (sensor) {
    case Sensor::accelerometer:
      return 'a';
    case Sensor::gyroscope:
      return 'g';
    case Sensor::magnetometer:
      return 'm';
  }
  return '?';
}

}  // namespace triax
