// ROS 1 bags (format 2.0), written to the ROS wiki's "Bags/Format/2.0" with rosbag's
// bag.py as the reference (see docs/formats.md): sensor_msgs/Imu, MagneticField and
// Temperature topics, chunks uncompressed, bz2 or lz4, each chunk decompressed
// alone so a bag of any size streams; header stamps (the record time where a stamp is zero).
// A chunk that does not decompress is skipped with a warning; a bag cut short is read up to
// the cut.
#pragma once

#include <string>

#include "triax/core/expected.hpp"
#include "triax/io/log_stream.hpp"
#include "triax/io/text_table.hpp"

namespace triax::io {

// By the first line, "#ROSBAG V2.0".
bool is_rosbag(const std::string& path);

Expected<LogContents> inspect_rosbag(const std::string& path, const ProgressCallback& progress = {});

Status read_rosbag(const std::string& path, const LogStream& stream, const LogSink& sink,
                   const ProgressCallback& progress = {});

}  // namespace triax::io
