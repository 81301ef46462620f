// What every log reader does with a stream's samples: count them, keep their span and rate,
// skip those that are not finite or whose stamp does not advance, and, for the stream being
// read, hand them on in blocks. Internal header.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>

#include "triax/io/log_stream.hpp"
#include "triax/io/median_step.hpp"

namespace triax::io::detail {

class StreamCollector {
 public:
  StreamCollector(LogStream stream, bool wanted) : stream_(std::move(stream)), wanted_(wanted) {}

  LogStream& stream() { return stream_; }
  bool wanted() const { return wanted_; }

  // One sample of the stream's sensors (the others' entries are ignored).
  void add(std::int64_t t_ns, const PerSensor<Eigen::Vector3d>& values, std::optional<double> temperature,
           const LogSink& sink);
  void skip() { ++stream_.skipped; }
  // The last block, and the rate.
  void finish(const LogSink& sink);

 private:
  void flush(const LogSink& sink);

  static constexpr Eigen::Index kBlockRows = 4096;
  LogStream stream_;
  bool wanted_;
  MedianStep steps_;
  std::vector<std::int64_t> t_ns_;
  PerSensor<Eigen::Matrix3Xd> x_;
  std::vector<double> temperature_;
};

}  // namespace triax::io::detail
