// One sensor's x, y, z columns streamed from a text or .npy file, block by block and in
// order, so a calibration of any length runs in bounded memory (the text reader's two
// threads may finish blocks out of order; they are put back in order here).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "triax/core/expected.hpp"
#include "triax/core/samples.hpp"
#include "triax/core/sensor.hpp"
#include "triax/io/npy.hpp"
#include "triax/io/recording.hpp"

namespace triax::io {

struct SampleBlock {
  const Eigen::Matrix3Xd& x;           // one column per sample
  std::span<const std::int64_t> t_ns;  // their stamps, when the time is read; else empty
};
using SampleSink = std::function<void(const SampleBlock& block)>;

// `options` as for load_recording (columns, skip_lines, time_unit, threads, progress); the
// time column is read when options.read_time and the file has one, checked as the loader
// checks it (strictly increasing, in the clock's range). Errors as the readers give them.
Status stream_sensor(const std::string& path, Sensor sensor, const LoadOptions& options, const SampleSink& sink);

// Several sensors' columns of a text file, block by block and in order: blocks[k] holds
// sensors[k]'s samples (the same rows in each), `expected_rows` the reader's estimate of the
// whole file's rows. No time column. `options` and the errors as for load_recording (the
// first sensor whose columns are missing named).
using SensorBlocksSink = std::function<void(std::span<const Samples> blocks, std::size_t expected_rows)>;
Status stream_text_sensors(const std::string& path, std::span<const Sensor> sensors, const LoadOptions& options,
                           const SensorBlocksSink& sink);

// The 0-based columns of `sensor` in an .npy array: 3 columns are x y z, 4 are t x y z,
// else named with --columns ("mx=2,my=3,mz=4", 1-based).
Expected<ColumnMap> npy_columns(const NpyHeader& header, const std::string& spec, Sensor sensor);

}  // namespace triax::io
