#include "stream_collector.hpp"

#include <algorithm>
#include <cmath>

namespace triax::io::detail {

void StreamCollector::add(std::int64_t t_ns, const PerSensor<Eigen::Vector3d>& values,
                          std::optional<double> temperature, const LogSink& sink) {
  for (Sensor s : stream_.sensors) {
    if (!values[s].allFinite()) {
      ++stream_.skipped;
      return;
    }
  }
  // A stamp that does not advance is a repeat, not a sample.
  if (stream_.count > 0 && t_ns <= stream_.last_ns) {
    ++stream_.skipped;
    return;
  }
  if (stream_.count == 0) stream_.first_ns = t_ns;
  stream_.last_ns = t_ns;
  ++stream_.count;
  steps_.add(t_ns);
  if (!wanted_) return;
  const auto row = static_cast<Eigen::Index>(t_ns_.size());
  t_ns_.push_back(t_ns);
  for (Sensor s : stream_.sensors) {
    Eigen::Matrix3Xd& x = x_[s];
    if (x.cols() == 0) x.resize(3, kBlockRows);
    x.col(row) = values[s];
  }
  if (stream_.temperature) temperature_.push_back(temperature ? *temperature : std::nan(""));
  if (static_cast<Eigen::Index>(t_ns_.size()) == kBlockRows) flush(sink);
}

void StreamCollector::flush(const LogSink& sink) {
  if (t_ns_.empty()) return;
  const auto rows = static_cast<Eigen::Index>(t_ns_.size());
  PerSensor<Eigen::Matrix3Xd> parts;
  LogBlock b;
  b.t_ns = t_ns_;
  for (Sensor s : stream_.sensors) {
    parts[s] = x_[s].leftCols(rows);
    b.sensors[s] = &parts[s];
  }
  if (!temperature_.empty()) b.temperature = temperature_;
  if (sink) sink(b);
  t_ns_.clear();
  temperature_.clear();
}

void StreamCollector::finish(const LogSink& sink) {
  if (wanted_) flush(sink);
  if (steps_.steps() > 0) stream_.rate_hz = 1e9 / static_cast<double>(std::max<std::int64_t>(1, steps_.median()));
}

}  // namespace triax::io::detail
