#include "triax/io/log_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>

#include "byte_source.hpp"
#include "triax/io/dataflash.hpp"
#include "triax/io/mcap.hpp"
#include "triax/io/rosbag.hpp"
#include "triax/io/rosbag2.hpp"
#include "triax/io/ulog.hpp"

namespace triax::io {

LogFormat log_format(const std::string& path) {
  if (is_ulog(path)) return LogFormat::ulog;
  if (is_dataflash(path)) return LogFormat::dataflash;
  if (is_rosbag(path)) return LogFormat::rosbag;
  if (is_mcap(path)) return LogFormat::mcap;
  if (is_rosbag2(path)) return LogFormat::rosbag2;
  return LogFormat::none;
}

Expected<LogContents> inspect_log(const std::string& path, const ProgressCallback& progress) {
  switch (log_format(path)) {
    case LogFormat::ulog:
      return inspect_ulog(path, progress);
    case LogFormat::dataflash:
      return inspect_dataflash(path, progress);
    case LogFormat::rosbag:
      return inspect_rosbag(path, progress);
    case LogFormat::rosbag2:
      return inspect_rosbag2(path, progress);
    case LogFormat::mcap:
      return inspect_mcap(path, progress);
    case LogFormat::none:
      break;
  }
  if (auto file = detail::require_regular_file(path); !file) return file.error();
  return Error{fmt::format("{}: not a log triax reads ({})", path, kLogFormats)};
}

Status read_log(const std::string& path, const LogStream& stream, const LogSink& sink,
                const ProgressCallback& progress) {
  switch (log_format(path)) {
    case LogFormat::ulog:
      return read_ulog(path, stream, sink, progress);
    case LogFormat::dataflash:
      return read_dataflash(path, stream, sink, progress);
    case LogFormat::rosbag:
      return read_rosbag(path, stream, sink, progress);
    case LogFormat::rosbag2:
      return read_rosbag2(path, stream, sink, progress);
    case LogFormat::mcap:
      return read_mcap(path, stream, sink, progress);
    case LogFormat::none:
      break;
  }
  return Error{fmt::format("{}: not a log triax reads ({})", path, kLogFormats)};
}

Expected<ChosenStream> choose_stream(const std::string& path, const LoadOptions& options) {
  // Inspecting is the first of two passes: progress shows half for each.
  ProgressCallback half;
  if (options.progress) {
    half = [&](std::uint64_t done, std::uint64_t total) { options.progress(done / 2, total); };
  }
  auto contents = inspect_log(path, half);
  if (!contents) return contents.error();
  StreamRequest request;
  request.name = options.stream;
  request.instance = options.instance;
  request.needed = options.required;
  if (request.needed.empty() && request.name.empty()) request.needed = {Sensor::accelerometer, Sensor::gyroscope};
  Error why;
  const LogStream* stream = find_stream(*contents, request, &why);
  if (!stream) return why;
  if (options.warning) {
    for (const std::string& w : contents->warnings) options.warning(w);
    if (stream->skipped > 0) {
      options.warning(
          fmt::format("{}: {} of stream {}'s {} samples skipped (a value not finite, or a stamp not "
                      "after the one before)",
                      path, stream->skipped, stream->name, stream->count + stream->skipped));
    }
  }
  ChosenStream out{std::move(*contents), *stream};
  return out;
}

Status read_chosen(const std::string& path, const ChosenStream& chosen, const LogSink& sink,
                   const ProgressCallback& progress) {
  // Reading is the second of the two passes.
  ProgressCallback second_half;
  if (progress) {
    second_half = [&](std::uint64_t done, std::uint64_t total) { progress(total / 2 + done / 2, total); };
  }
  return read_log(path, chosen.stream, sink, second_half);
}

Expected<Recording> load_log(const std::string& path, const LoadOptions& options) {
  auto chosen = choose_stream(path, options);
  if (!chosen) return chosen.error();
  const LogStream& stream = chosen->stream;
  std::vector<Sensor> kept;
  for (Sensor s : stream.sensors) {
    const bool required = std::find(options.required.begin(), options.required.end(), s) != options.required.end();
    if (required || !options.only_required) kept.push_back(s);
  }
  Recording rec;
  rec.path = path;
  rec.t_ns.reserve(stream.count);
  for (Sensor s : kept) rec.sensors[s] = Eigen::Matrix3Xd(3, static_cast<Eigen::Index>(stream.count));
  if (stream.temperature) rec.temperature.reserve(stream.count);
  std::size_t row = 0;
  auto s = read_chosen(
      path, *chosen,
      [&](const LogBlock& b) {
        const std::size_t n = b.t_ns.size();
        if (row + n > stream.count) return;  // the file changed between the passes
        rec.t_ns.insert(rec.t_ns.end(), b.t_ns.begin(), b.t_ns.end());
        for (Sensor sensor : kept) {
          rec[sensor].middleCols(static_cast<Eigen::Index>(row), static_cast<Eigen::Index>(n)) = *b.sensors[sensor];
        }
        if (stream.temperature)
          rec.temperature.insert(rec.temperature.end(), b.temperature.begin(), b.temperature.end());
        row += n;
      },
      options.progress);
  if (!s) return s.error();
  if (row != stream.count) {
    return Error{fmt::format("{}: stream {} gave {} samples on reading and {} on inspection: did the file change?",
                             path, stream.name, row, stream.count)};
  }
  if (rec.temperature.size() != row) rec.temperature.clear();
  // Inspection took the median step of these very stamps (strictly increasing, so it is > 0).
  if (row >= 2) rec.rate_hz = stream.rate_hz;
  return rec;
}

}  // namespace triax::io
