#include "triax/io/sensor_stream.hpp"

#include <fmt/format.h>

#include <map>
#include <mutex>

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
    return Error{fmt::format("{}: an array of {} columns; name the {} columns with --columns {p}x=N,{p}y=N,{p}z=N",
                             header.path, header.cols, to_string(sensor), fmt::arg("p", p))};
  }
  return map;
}

namespace {

Eigen::Matrix3Xd to_block(const std::vector<std::vector<double>>& block, std::size_t rows,
                          const std::array<int, 3>& at) {
  Eigen::Matrix3Xd x(3, static_cast<Eigen::Index>(rows));
  for (std::size_t i = 0; i < rows; ++i) {
    for (int k = 0; k < 3; ++k) x(k, static_cast<Eigen::Index>(i)) = block[static_cast<std::size_t>(at[k])][i];
  }
  return x;
}

}  // namespace

Status stream_sensor(const std::string& path, Sensor sensor, const LoadOptions& options, const SampleSink& sink) {
  if (is_npy_path(path)) {
    auto header = inspect_npy(path);
    if (!header) return header.error();
    auto map = npy_columns(*header, options.columns, sensor);
    if (!map) return map.error();
    const auto cols = *(*map)[sensor];
    return read_npy_columns(
        *header, {cols[0], cols[1], cols[2]},
        [&](const std::vector<std::vector<double>>& block, std::size_t rows, std::size_t) {
          sink(to_block(block, rows, {0, 1, 2}));
        },
        options.progress);
  }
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
  // Blocks arrive from two threads; hand them on in row order.
  std::mutex mutex;
  std::size_t next = 0;
  std::map<std::size_t, Eigen::Matrix3Xd> waiting;
  read.sink.reserve = [](std::size_t, std::size_t) {};
  read.sink.store = [&](const std::vector<std::vector<double>>& block, std::size_t rows, std::size_t offset) {
    Eigen::Matrix3Xd x = to_block(block, rows, {0, 1, 2});
    std::lock_guard<std::mutex> lock(mutex);
    waiting.emplace(offset, std::move(x));
    while (!waiting.empty() && waiting.begin()->first == next) {
      next += static_cast<std::size_t>(waiting.begin()->second.cols());
      sink(waiting.begin()->second);
      waiting.erase(waiting.begin());
    }
  };
  auto table = read_text_table(*format, read);
  if (!table) return table.error();
  if (!waiting.empty()) return Error{fmt::format("{}: internal error: rows after {} were not delivered", path, next)};
  return Ok{};
}

}  // namespace triax::io
