// What ROS 1 bags, rosbag2 and MCAP files share: topics of sensor_msgs/Imu, MagneticField and
// Temperature, each a stream, their messages decoded from ROS 1 serialization or CDR (ROS 2)
// by the message definitions (ros/common_msgs, ros2/common_interfaces), stamped by their
// header, or by the container's receive time where a header stamp is zero. Internal header.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "stream_collector.hpp"
#include "triax/io/log_stream.hpp"

namespace triax::io::detail {

enum class RosType { imu, magnetic_field, temperature };
// "sensor_msgs/Imu" (ROS 1) or "sensor_msgs/msg/Imu" (ROS 2); nothing for a type not read.
std::optional<RosType> ros_type(std::string_view type);

enum class RosEncoding { ros1, cdr };

// The topics of one bag (which may span several files), one stream each.
class RosTopics {
 public:
  RosTopics(const LogStream* wanted, LogSink sink) : wanted_(wanted), sink_(std::move(sink)) {}

  // A connection or channel of `topic`: its handle, or -1 for a type not read. Several
  // connections of one topic share its stream.
  int topic(const std::string& topic, std::string_view type);
  // Whether a message of this handle must be decoded (every one on inspection, only the
  // wanted stream's on reading).
  bool needed(int handle) const;
  // One message of that handle: decoded, or counted as skipped where it does not decode.
  void message(int handle, RosEncoding encoding, std::span<const std::uint8_t> data, std::int64_t receive_ns);
  // The streams, by topic, into `contents`.
  void finish(LogContents& contents);

 private:
  struct Topic {
    RosType type;
    StreamCollector collector;
  };
  const LogStream* wanted_;
  LogSink sink_;
  std::vector<Topic> topics_;
  std::map<std::string, int> by_name_;
};

}  // namespace triax::io::detail
