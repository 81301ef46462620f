// The files a ROS 2 bag is made of, each read into the bag's topics: an MCAP file (alone, or
// one of a rosbag2 folder's) and a rosbag2 .db3 file. Internal header.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "ros_message.hpp"
#include "triax/io/text_table.hpp"

namespace triax::io::detail {

// Damage read past goes to `warnings`; an error is a file that cannot be read at all. Progress
// counts `done_before` bytes of earlier files out of `total`.
struct FileProgress {
  ProgressCallback callback;
  std::uint64_t done_before = 0;
  std::uint64_t total = 0;
  void operator()(std::uint64_t done) const {
    if (callback) callback(std::min(done_before + done, total), total);
  }
};

Status read_mcap_file(const std::string& path, RosTopics& topics, std::vector<std::string>& warnings,
                      std::vector<std::string>& description, const FileProgress& progress);

// `compressed_messages`: rosbag2's compression_mode MESSAGE, each blob a zstd frame.
Status read_db3_file(const std::string& path, bool compressed_messages, RosTopics& topics,
                     std::vector<std::string>& warnings, const FileProgress& progress);

}  // namespace triax::io::detail
