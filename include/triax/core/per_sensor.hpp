// One value for each of the three sensors, reached by Sensor and by nothing else: a slot
// cannot be taken by a stray 0, 1 or 2, and no caller casts an enum to an index.
#pragma once

#include <array>
#include <cstddef>
#include <utility>

#include "triax/core/sensor.hpp"

namespace triax {

template <class T>
class PerSensor {
 public:
  PerSensor() = default;
  PerSensor(T accelerometer, T gyroscope, T magnetometer)
      : values_{std::move(accelerometer), std::move(gyroscope), std::move(magnetometer)} {}

  T& operator[](Sensor sensor) { return values_[static_cast<std::size_t>(sensor)]; }
  const T& operator[](Sensor sensor) const { return values_[static_cast<std::size_t>(sensor)]; }

  // The same value for every sensor.
  void fill(const T& value) { values_.fill(value); }

  // The three in the order of kAllSensors.
  auto begin() { return values_.begin(); }
  auto end() { return values_.end(); }
  auto begin() const { return values_.begin(); }
  auto end() const { return values_.end(); }

  friend bool operator==(const PerSensor&, const PerSensor&) = default;

 private:
  std::array<T, 3> values_{};
};

}  // namespace triax
