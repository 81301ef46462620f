#include "ros_message.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>

#include "byte_source.hpp"

namespace triax::io::detail {

std::optional<RosType> ros_type(std::string_view type) {
  // ROS 2 puts the interface kind between package and name.
  std::string name(type);
  if (const auto msg = name.find("/msg/"); msg != std::string::npos) name.erase(msg, 4);
  if (name == "sensor_msgs/Imu") return RosType::imu;
  if (name == "sensor_msgs/MagneticField") return RosType::magnetic_field;
  if (name == "sensor_msgs/Temperature") return RosType::temperature;
  return std::nullopt;
}

namespace {

using Bytes = std::span<const std::uint8_t>;

// A message's fields in order. ROS 1: little-endian, packed. CDR (XCDR1): a 4-byte
// encapsulation header (0x0001 little-endian, 0x0000 big-endian), then each primitive aligned
// to its size, counted from the byte after that header.
class Wire {
 public:
  Wire(RosEncoding encoding, Bytes b) : cdr_(encoding == RosEncoding::cdr), b_(b) {
    if (!cdr_) return;
    if (b_.size() < 4 || b_[0] != 0 || b_[1] > 1) {
      ok_ = false;
      return;
    }
    swap_ = (b_[1] == 0) != (std::endian::native == std::endian::big);
    b_ = b_.subspan(4);
  }

  bool ok() const { return ok_; }

  template <class T>
  T get() {
    if (cdr_) pos_ = (pos_ + sizeof(T) - 1) / sizeof(T) * sizeof(T);
    if (!ok_ || pos_ > b_.size() || sizeof(T) > b_.size() - pos_) {
      ok_ = false;
      return T{};
    }
    std::array<std::uint8_t, sizeof(T)> raw;
    std::memcpy(raw.data(), b_.data() + pos_, sizeof(T));
    if (swap_) std::reverse(raw.begin(), raw.end());
    pos_ += sizeof(T);
    T v;
    std::memcpy(&v, raw.data(), sizeof(T));
    return v;
  }
  void skip_doubles(int n) {
    for (int k = 0; k < n; ++k) get<double>();
  }
  void skip_string() {
    // Both: a uint32 length and the bytes (CDR counts and writes a closing NUL).
    const auto n = get<std::uint32_t>();
    if (!ok_ || n > b_.size() - pos_) {
      ok_ = false;
      return;
    }
    pos_ += n;
  }
  Eigen::Vector3d vector3() {
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) v[k] = get<double>();
    return v;
  }
  // std_msgs/Header: ROS 1 seq, stamp, frame_id; ROS 2 stamp (int32 sec, uint32 nanosec), frame_id.
  std::int64_t header_stamp_ns() {
    if (!cdr_) get<std::uint32_t>();
    const std::int64_t sec = cdr_ ? std::int64_t{get<std::int32_t>()} : std::int64_t{get<std::uint32_t>()};
    const std::uint32_t nsec = get<std::uint32_t>();
    skip_string();
    return sec * 1'000'000'000 + nsec;
  }

 private:
  bool cdr_;
  bool swap_ = false;
  bool ok_ = true;
  Bytes b_;
  std::size_t pos_ = 0;
};

LogStream stream_of(const std::string& topic, RosType type) {
  LogStream s;
  s.name = s.topic = topic;
  s.instance = 0;
  s.units = {"m/s^2", "rad/s", "T"};
  switch (type) {
    case RosType::imu:
      s.sensors = {Sensor::accelerometer, Sensor::gyroscope};
      s.note = "sensor_msgs/Imu at its header stamps (REP 103 units; the receive time where a stamp is zero)";
      break;
    case RosType::magnetic_field:
      s.sensors = {Sensor::magnetometer};
      s.note = "sensor_msgs/MagneticField at its header stamps (REP 103 units; the receive time where a stamp is zero)";
      break;
    case RosType::temperature:
      s.temperature = true;
      s.note = "sensor_msgs/Temperature in deg C at its header stamps (the receive time where a stamp is zero)";
      break;
  }
  return s;
}

}  // namespace

int RosTopics::topic(const std::string& topic, std::string_view type) {
  const auto t = ros_type(type);
  if (!t || topic.empty()) return -1;
  if (auto it = by_name_.find(topic); it != by_name_.end())
    return topics_[static_cast<std::size_t>(it->second)].type == *t ? it->second : -1;
  const bool chosen = wanted_ && wanted_->topic == topic;
  topics_.push_back(Topic{*t, StreamCollector(stream_of(topic, *t), chosen)});
  const int handle = static_cast<int>(topics_.size()) - 1;
  by_name_.emplace(topic, handle);
  return handle;
}

bool RosTopics::needed(int handle) const {
  if (handle < 0) return false;
  return !wanted_ || topics_[static_cast<std::size_t>(handle)].collector.wanted();
}

void RosTopics::message(int handle, RosEncoding encoding, Bytes data, std::int64_t receive_ns) {
  if (!needed(handle)) return;
  Topic& topic = topics_[static_cast<std::size_t>(handle)];
  Wire w(encoding, data);
  std::int64_t t_ns = w.header_stamp_ns();
  if (t_ns == 0) t_ns = receive_ns;  // no stamp: the time the bag recorded the message
  PerSensor<Eigen::Vector3d> v;
  std::optional<double> temperature;
  switch (topic.type) {
    case RosType::imu:
      // orientation (4), its covariance (9), angular_velocity, its covariance, linear_acceleration.
      w.skip_doubles(13);
      v[Sensor::gyroscope] = w.vector3();
      w.skip_doubles(9);
      v[Sensor::accelerometer] = w.vector3();
      break;
    case RosType::magnetic_field:
      v[Sensor::magnetometer] = w.vector3();
      break;
    case RosType::temperature:
      temperature = w.get<double>();
      break;
  }
  if (!w.ok() || (temperature && !std::isfinite(*temperature))) {
    topic.collector.skip();
    return;
  }
  topic.collector.add(t_ns, v, temperature, sink_);
}

void RosTopics::finish(LogContents& contents) {
  for (const auto& [name, handle] : by_name_) {
    StreamCollector& c = topics_[static_cast<std::size_t>(handle)].collector;
    c.finish(sink_);
    contents.streams.push_back(c.stream());
  }
}

}  // namespace triax::io::detail
