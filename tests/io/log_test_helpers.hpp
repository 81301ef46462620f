// What the log readers' tests ask of a log: a stream by name, and its samples' means.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <string>

#include "triax/io/log_file.hpp"

namespace triax::io::log_test {

inline const LogStream& stream_named(const LogContents& c, const std::string& name) {
  for (const LogStream& s : c.streams) {
    if (s.name == name) return s;
  }
  ADD_FAILURE() << "no stream " << name;
  static const LogStream none;
  return none;
}

struct Means {
  std::size_t rows = 0;
  std::array<Eigen::Vector3d, 3> mean{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double temperature = 0;
  std::int64_t first_ns = 0, last_ns = 0;
};

inline Means read_means(const std::string& path, const LogStream& s) {
  Means m;
  auto status = read_log(path, s, [&](const LogBlock& b) {
    if (m.rows == 0) m.first_ns = b.t_ns.front();
    m.last_ns = b.t_ns.back();
    for (Sensor x : s.sensors) m.mean[static_cast<int>(x)] += b.sensors[static_cast<int>(x)]->rowwise().sum();
    for (double t : b.temperature) m.temperature += t;
    m.rows += b.t_ns.size();
  });
  EXPECT_TRUE(status) << status.error().message;
  for (auto& v : m.mean) v /= static_cast<double>(m.rows);
  m.temperature /= static_cast<double>(m.rows);
  return m;
}

}  // namespace triax::io::log_test
