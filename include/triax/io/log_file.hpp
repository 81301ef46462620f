// A log in any format triax reads, told by its first bytes (a ROS 2 bag folder by its files): inspected, one stream
// read, or one stream loaded as a Recording (what load_recording and stream_sensor do for a log).
#pragma once

#include <string>

#include "triax/core/expected.hpp"
#include "triax/io/log_stream.hpp"
#include "triax/io/recording.hpp"

namespace triax::io {

enum class LogFormat { none, ulog, dataflash, rosbag, rosbag2, mcap };
LogFormat log_format(const std::string& path);
// The formats, as messages and help texts name them.
inline constexpr const char* kLogFormats = "ULog, DataFlash, ROS 1 bag, ROS 2 bag (sqlite3 or MCAP), MCAP";
inline bool is_log(const std::string& path) { return log_format(path) != LogFormat::none; }

Expected<LogContents> inspect_log(const std::string& path, const ProgressCallback& progress = {});
Status read_log(const std::string& path, const LogStream& stream, const LogSink& sink,
                const ProgressCallback& progress = {});

// The stream options.stream names, or by default the fastest holding options.required (both
// the accelerometer and the gyroscope when nothing is required): every sensor it holds, or
// the required ones alone with options.only_required, its temperature, its stamps. The log's
// warnings and the samples it skipped go to options.warning.
Expected<Recording> load_log(const std::string& path, const LoadOptions& options);

// The stream and its contents as load_log chose them, for a caller that streams it itself.
struct ChosenStream {
  LogContents contents;
  LogStream stream;
};
Expected<ChosenStream> choose_stream(const std::string& path, const LoadOptions& options);
// The chosen stream's samples, progress continuing where choose_stream's left off.
Status read_chosen(const std::string& path, const ChosenStream& chosen, const LogSink& sink,
                   const ProgressCallback& progress);

}  // namespace triax::io
