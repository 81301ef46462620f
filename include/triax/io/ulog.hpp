// PX4 ULog (.ulg), written to the ULog file format page of the PX4 user guide (see
// docs/formats.md): the IMU streams it holds (sensor_combined, sensor_accel, sensor_gyro,
// sensor_mag, vehicle_magnetometer, each instance apart), its parameters and its hardware,
// read forward in one pass with the structs built from the log's own format messages. A log
// cut short or damaged is read up to the damage (and past it, from the next sync marker),
// with a warning giving the offset.
#pragma once

#include <string>

#include "triax/core/expected.hpp"
#include "triax/io/log_stream.hpp"
#include "triax/io/text_table.hpp"

namespace triax::io {

// By the file's first bytes (the magic "ULog" 01 12 35).
bool is_ulog(const std::string& path);

Expected<LogContents> inspect_ulog(const std::string& path, const ProgressCallback& progress = {});

// The samples of one stream of inspect_ulog's, in order; warnings as inspect gave them.
Status read_ulog(const std::string& path, const LogStream& stream, const LogSink& sink,
                 const ProgressCallback& progress = {});

}  // namespace triax::io
