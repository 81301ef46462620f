// What a flight log or a bag holds, in triax's terms: streams of timed triaxial samples
// (an accelerometer and a gyroscope, or a magnetometer), each with its units, rate and span,
// and the log's parameters. The readers of each format (ULog, ...) describe a log this way
// and hand a stream's samples on block by block, so that no log is ever loaded whole.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "triax/core/error.hpp"
#include "triax/core/per_sensor.hpp"

namespace triax::io {

struct LogStream {
  std::string name;   // as --stream takes it: "sensor_combined", "sensor_accel[1]"
  std::string topic;  // the name without the instance
  int instance = 0;
  std::vector<Sensor> sensors;
  PerSensor<std::string> units;  // in the log's terms after conversion
  bool temperature = false;      // a temperature field beside the samples
  std::optional<std::uint32_t> device_id;
  std::size_t count = 0;      // samples with finite values
  std::size_t skipped = 0;    // samples left out: a value not finite, a stamp not advancing
  std::int64_t first_ns = 0;  // the log's own clock (boot time, or the epoch for ROS)
  std::int64_t last_ns = 0;
  double rate_hz = 0.0;  // from the median step
  std::string note;      // what a user should know ("calibrated by PX4 before logging")

  bool has(Sensor s) const;
};

struct LogParameter {
  std::string name;
  double value = 0.0;
};

struct LogContents {
  std::string path;
  std::string format;                    // "ULog v1", ...
  std::vector<std::string> description;  // the log's own words: hardware, firmware
  std::vector<LogStream> streams;        // the ones triax can read, by name
  std::vector<LogParameter> parameters;  // the last value of each, in the log's order
  std::vector<std::string> warnings;     // damage read past, with its offset
};

// One block of a stream: rows [0, t_ns.size()), sensors as the stream holds them (one
// column per sample), the temperature when it has one (NaN where a row lacks it).
struct LogBlock {
  std::span<const std::int64_t> t_ns;
  PerSensor<const Eigen::Matrix3Xd*> sensors;  // null when absent
  std::span<const double> temperature;
};
using LogSink = std::function<void(const LogBlock& block)>;
using WarningSink = std::function<void(const std::string& warning)>;

// The stream a request names ("sensor_accel[1]", or "sensor_accel" with `instance`), or by
// default the fastest holding every sensor in `needed`. Errors list what the log has.
struct StreamRequest {
  std::string name;   // empty: the default
  int instance = -1;  // -1: from the name, else 0
  std::vector<Sensor> needed;
};
const LogStream* find_stream(const LogContents& contents, const StreamRequest& request, Error* why);

// The magnetometer stream beside an IMU stream: one calibrated by the firmware, or not, as
// `imu` is (PX4's sensor_combined goes with vehicle_magnetometer, sensor_accel with
// sensor_mag), the fastest of those; nothing where the log has none.
const LogStream* magnetometer_beside(const LogContents& contents, const LogStream& imu);

}  // namespace triax::io
