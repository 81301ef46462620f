// A recording: timestamps and the triaxial sensors found in a file, in the file's
// own units. Columns are found by header name or given explicitly.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/core/per_sensor.hpp"
#include "triax/io/median_step.hpp"
#include "triax/io/text_table.hpp"

namespace triax::io {

// 0-based column indices of the time and of each sensor's x, y, z.
struct ColumnMap {
  std::optional<int> time;
  std::optional<int> temperature;
  PerSensor<std::optional<std::array<int, 3>>> sensors;

  std::optional<std::array<int, 3>>& operator[](Sensor s) { return sensors[s]; }
  const std::optional<std::array<int, 3>>& operator[](Sensor s) const { return sensors[s]; }
};

// Finds columns by header name, case-insensitively and ignoring '_', '.', '-' and a
// bracketed unit: t/time/timestamp; ax, acc_x, accel_x; gx, gyr_x, gyro_x; mx, mag_x;
// temp/temperature/temp_c/imu_temp/t_imu (deg C).
// `explicit_spec` ("ax=2,ay=3,az=4,t=1,temp=5", 1-based numbers or header names) overrides.
// Generic x, y, z columns (a headerless 3- or 4-column file) are given to
// `primary`, the sensor the command is about.
Expected<ColumnMap> resolve_columns(const TextFormat& format, const std::string& explicit_spec,
                                    std::optional<Sensor> primary);

enum class TimeUnit { s, ms, us, ns };
std::optional<TimeUnit> time_unit_from_string(std::string_view name);

struct Recording {
  std::string path;
  std::vector<std::int64_t> t_ns;                      // empty without a time column
  double rate_hz = 0.0;                                // from the timestamps, or given; 0: unknown
  PerSensor<std::optional<Eigen::Matrix3Xd>> sensors;  // one column per sample
  std::vector<double> temperature;                     // per sample, deg C (a log's); else empty

  std::size_t size() const;
  bool has(Sensor s) const { return sensors[s].has_value(); }
  const Eigen::Matrix3Xd& operator[](Sensor s) const { return *sensors[s]; }
  Eigen::Matrix3Xd& operator[](Sensor s) { return *sensors[s]; }
  // Seconds since the first sample, from timestamps or the rate.
  double time_s(std::size_t i) const;
};

struct LoadOptions {
  std::size_t skip_lines = 0;
  std::string columns;            // explicit column spec, see resolve_columns
  std::vector<Sensor> required;   // error if any of these is not in the file
  bool only_required = false;     // read just the required sensors (and the time and temperature)
  bool read_time = true;          // false: ignore the time column (no rate needed)
  bool read_temperature = true;   // a temperature column, where the file has one
  std::optional<Sensor> primary;  // gets generic x, y, z columns
  double rate_hz = 0.0;           // used when there is no time column
  TimeUnit time_unit = TimeUnit::s;
  int threads = 0;
  ProgressCallback progress;
  // Logs (ULog, ...): the stream to read (see find_stream), and where the reader's warnings go
  // (damage read past, samples skipped); the library never prints them.
  std::string stream;
  int instance = -1;
  std::function<void(const std::string&)> warning;
  // Rows [first_row, first_row + rows) of `partial` have arrived: for a text file as they
  // are read, in file order, one call at a time, on a reading thread (work on them overlaps
  // the parse of the rows after them; the time column is not yet checked for a rate); for
  // a log, once with every row, at the end. Each row is passed once.
  std::function<void(const Recording& partial, std::size_t first_row, std::size_t rows)> on_rows;

  Status validate() const;
};

// "FILE: found no magnetometer columns, expected mx,my,mz ...; the file's columns are: ...".
Error missing_columns(const TextFormat& format, Sensor sensor);

// "FILE: no time column and no sample rate{why}: give LoadOptions::rate_hz" (a rate to give,
// or a time column, is what the caller can do about it).
Error no_sample_rate(const std::string& path, std::string_view why = {});

// The rate of a median step, or why there is none ("FILE: the timestamps do not advance").
Expected<double> rate_from_steps(MedianStep& steps, const std::string& path);

// A time column's unit in nanoseconds, and the largest stamp (in that unit) a recording
// takes: +-4.6e18 ns, so that every difference of two stamps fits an int64 too.
double nanoseconds_per(TimeUnit unit);
double time_limit(TimeUnit unit);

// Reads the sensors found in the file (all of them, or at least `required`).
Expected<Recording> load_recording(const std::string& path, const LoadOptions& options);

}  // namespace triax::io
