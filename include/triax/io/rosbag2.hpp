// ROS 2 bags as rosbag2 writes them: a folder holding metadata.yaml and its files, sqlite3
// (.db3) or MCAP, read in the order metadata.yaml lists them; a folder without metadata.yaml
// (a recording that was not closed) by its .db3 or .mcap files in the order of their
// numbers; or one .db3 file alone. The sqlite3 schema is rosbag2_storage_sqlite3's (topics,
// messages); the messages are CDR (see ros_message.hpp and docs/formats.md), each zstd
// compressed where metadata.yaml says compression_mode MESSAGE.
#pragma once

#include <string>

#include "triax/core/expected.hpp"
#include "triax/io/log_stream.hpp"
#include "triax/io/text_table.hpp"

namespace triax::io {

// A folder with metadata.yaml, .db3 or .mcap files, or a file starting "SQLite format 3".
bool is_rosbag2(const std::string& path);

Expected<LogContents> inspect_rosbag2(const std::string& path, const ProgressCallback& progress = {});

Status read_rosbag2(const std::string& path, const LogStream& stream, const LogSink& sink,
                    const ProgressCallback& progress = {});

}  // namespace triax::io
