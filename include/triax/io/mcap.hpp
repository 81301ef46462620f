// MCAP files (the ros2 profile, CDR messages; ros1 messages too), written to the MCAP
// specification (see docs/formats.md): sensor_msgs Imu, MagneticField and Temperature
// channels, chunks uncompressed, zstd or lz4, each decompressed alone and checked against
// its CRC, so a file of any size streams. Schemas and channels are taken from the summary
// when the file has one, else as they come. A file cut short is read up to the cut.
#pragma once

#include <string>

#include "triax/core/expected.hpp"
#include "triax/io/log_stream.hpp"
#include "triax/io/text_table.hpp"

namespace triax::io {

// By its magic, 0x89 "MCAP0\r\n".
bool is_mcap(const std::string& path);

Expected<LogContents> inspect_mcap(const std::string& path, const ProgressCallback& progress = {});

Status read_mcap(const std::string& path, const LogStream& stream, const LogSink& sink,
                 const ProgressCallback& progress = {});

}  // namespace triax::io
