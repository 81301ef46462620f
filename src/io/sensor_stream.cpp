#include "triax/io/sensor_stream.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "interleave_xyz.hpp"
#include "triax/io/log_file.hpp"

namespace triax::io {

Expected<ColumnMap> npy_columns(const NpyHeader& header, const std::string& spec, Sensor sensor) {
  TextFormat format;
  format.path = header.path;
  if (header.cols == 4) {
    format.names = {"t", "x", "y", "z"};
  } else if (header.cols == 3) {
    format.names = {"x", "y", "z"};
  } else {
    for (std::size_t c = 0; c < header.cols; ++c) format.names.push_back(std::to_string(c + 1));
  }
  auto map = resolve_columns(format, spec, sensor);
  if (!map) return map.error();
  if (!(*map)[sensor]) {
    const char p = column_prefix(sensor);
    return (Message{} << fmt::format("{}: an array of {} columns; name the {} columns with ", header.path, header.cols,
                                     to_string(sensor))
                      << mention("LoadOptions::columns", fmt::format("{p}x=N,{p}y=N,{p}z=N", fmt::arg("p", p))))
        .error(ErrorCode::bad_input);
  }
  return map;
}

namespace {

// One block of the reader's columns: slots 0..2 the sensor's x, y, z, slot 3 the time.
struct Block {
  Eigen::Matrix3Xd x;
  std::vector<std::int64_t> t_ns;
};

// `Columns`: the npy reader's vectors, or the text reader's BlockColumns.
template <class Columns>
Block to_block(const Columns& columns, std::size_t rows, bool timed, double to_ns) {
  Block b;
  b.x.resize(3, static_cast<Eigen::Index>(rows));
  detail::interleave_xyz(columns[0].data(), columns[1].data(), columns[2].data(), rows, b.x.data());
  if (timed) {
    b.t_ns.resize(rows);
    for (std::size_t i = 0; i < rows; ++i) b.t_ns[i] = std::llround(columns[3][i] * to_ns);
  }
  return b;
}

Status stream_npy(const std::string& path, Sensor sensor, const LoadOptions& options, const SampleSink& sink) {
  auto header = inspect_npy(path);
  if (!header) return header.error();
  auto map = npy_columns(*header, options.columns, sensor);
  if (!map) return map.error();
  const auto cols = *(*map)[sensor];
  std::vector<int> columns{cols[0], cols[1], cols[2]};
  const bool timed = options.read_time && map->time;
  if (timed) columns.push_back(*map->time);
  NpyTimeCheck time_check(path, time_limit(options.time_unit));
  Status status = Ok{};
  auto read = read_npy_columns(
      *header, columns,
      [&](const std::vector<std::vector<double>>& values, std::size_t rows, std::size_t first_row) {
        if (!status) return;
        if (timed) status = time_check.check(values[3], rows, first_row);
        if (!status) return;
        const Block b = to_block(values, rows, timed, nanoseconds_per(options.time_unit));
        sink({b.x, b.t_ns});
      },
      options.progress);
  if (!read) return read.error();
  return status;
}

// A log's stream: the one options name, or the fastest holding `sensor`.
Status stream_log(const std::string& path, Sensor sensor, const LoadOptions& options, const SampleSink& sink) {
  LoadOptions o = options;
  o.required = {sensor};
  auto chosen = choose_stream(path, o);
  if (!chosen) return chosen.error();
  return read_chosen(
      path, *chosen,
      [&](const LogBlock& b) {
        sink({*b.sensors[sensor], options.read_time ? b.t_ns : std::span<const std::int64_t>()});
      },
      options.progress);
}

}  // namespace

Status stream_sensor(const std::string& path, Sensor sensor, const LoadOptions& options, const SampleSink& sink) {
  if (auto valid = options.validate(); !valid) return valid;
  if (is_npy_path(path)) return stream_npy(path, sensor, options, sink);
  if (is_log(path)) return stream_log(path, sensor, options, sink);
  auto format = inspect_text(path, options.skip_lines);
  if (!format) return format.error();
  auto map = resolve_columns(*format, options.columns, sensor);
  if (!map) return map.error();
  if (!(*map)[sensor]) return missing_columns(*format, sensor);
  const auto cols = *(*map)[sensor];
  ReadOptions read;
  read.threads = options.threads;
  read.progress = options.progress;
  read.columns = {cols[0], cols[1], cols[2]};
  const bool timed = options.read_time && map->time;
  if (timed) {
    read.columns.push_back(*map->time);
    read.increasing_column = *map->time;
    read.increasing_limit = time_limit(options.time_unit);
  }
  const double to_ns = nanoseconds_per(options.time_unit);
  // Blocks arrive in row order, one at a time.
  read.sink.reserve = [](std::size_t, std::size_t) {};
  read.sink.store = [&](const std::vector<BlockColumn>& values, std::size_t rows, std::size_t) {
    const Block b = to_block(values, rows, timed, to_ns);
    sink({b.x, b.t_ns});
  };
  auto table = read_text_table(*format, read);
  if (!table) return table.error();
  return Ok{};
}

Status stream_text_sensors(const std::string& path, std::span<const Sensor> sensors, const LoadOptions& options,
                           const SensorBlocksSink& sink) {
  if (auto valid = options.validate(); !valid) return valid;
  auto format = inspect_text(path, options.skip_lines);
  if (!format) return format.error();
  auto map = resolve_columns(*format, options.columns, options.primary);
  if (!map) return map.error();
  ReadOptions read;
  read.threads = options.threads;
  read.progress = options.progress;
  std::vector<std::array<std::size_t, 3>> slots;  // each sensor's x, y, z among read.columns
  for (Sensor s : sensors) {
    if (!(*map)[s]) return missing_columns(*format, s);
    std::array<std::size_t, 3> slot{};
    for (std::size_t k = 0; k < 3; ++k) {
      const int column = (*(*map)[s])[k];
      auto at = std::find(read.columns.begin(), read.columns.end(), column);
      if (at == read.columns.end()) at = read.columns.insert(at, column);
      slot[k] = static_cast<std::size_t>(at - read.columns.begin());
    }
    slots.push_back(slot);
  }
  std::size_t expected = 0;
  // Each sensor's block in a matrix kept from one block to the next, grown only for a longer
  // block (fresh memory is what costs).
  std::vector<Eigen::Matrix3Xd> buffers(sensors.size());
  std::vector<Samples> blocks;
  read.sink.reserve = [&](std::size_t, std::size_t expected_rows) { expected = expected_rows; };
  read.sink.store = [&](const std::vector<BlockColumn>& values, std::size_t rows, std::size_t) {
    const auto n = static_cast<Eigen::Index>(rows);
    blocks.clear();
    for (std::size_t s = 0; s < buffers.size(); ++s) {
      Eigen::Matrix3Xd& x = buffers[s];
      if (x.cols() < n) x.resize(3, n + n / 4);
      detail::interleave_xyz(values[slots[s][0]].data(), values[slots[s][1]].data(), values[slots[s][2]].data(), rows,
                             x.data());
      blocks.emplace_back(x.leftCols(n));
    }
    sink(blocks, expected);
  };
  auto table = read_text_table(*format, read);
  if (!table) return table.error();
  return Ok{};
}

}  // namespace triax::io
