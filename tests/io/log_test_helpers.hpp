// What the log readers' tests ask of a log: a stream by name, and its samples' means.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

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
  PerSensor<Eigen::Vector3d> mean{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double temperature = 0;
  std::int64_t first_ns = 0, last_ns = 0;
};

inline Means read_means(const std::string& path, const LogStream& s) {
  Means m;
  auto status = read_log(path, s, [&](const LogBlock& b) {
    if (m.rows == 0) m.first_ns = b.t_ns.front();
    m.last_ns = b.t_ns.back();
    for (Sensor x : s.sensors) m.mean[x] += b.sensors[x]->rowwise().sum();
    for (double t : b.temperature) m.temperature += t;
    m.rows += b.t_ns.size();
  });
  EXPECT_TRUE(status) << status.error().message;
  for (auto& v : m.mean) v /= static_cast<double>(m.rows);
  m.temperature /= static_cast<double>(m.rows);
  return m;
}

// A mean against the README's, which prints 6 significant decimals.
inline void expect_mean(const Eigen::Vector3d& got, const Eigen::Vector3d& readme, double scale = 1.0) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], readme[k], 6e-7 * scale) << k;
}

// Every sample of a stream, to compare one container with another to the last bit.
struct Samples {
  std::vector<std::int64_t> t_ns;
  std::vector<double> values;  // the stream's sensors, then its temperature, row by row
  bool operator==(const Samples&) const = default;
};

inline Samples read_samples(const std::string& path, const LogStream& s) {
  Samples out;
  auto status = read_log(path, s, [&](const LogBlock& b) {
    for (std::size_t i = 0; i < b.t_ns.size(); ++i) {
      out.t_ns.push_back(b.t_ns[i]);
      for (Sensor x : s.sensors) {
        for (int k = 0; k < 3; ++k) out.values.push_back((*b.sensors[x])(k, static_cast<Eigen::Index>(i)));
      }
      if (!b.temperature.empty()) out.values.push_back(b.temperature[i]);
    }
  });
  EXPECT_TRUE(status) << status.error().message;
  return out;
}

// The samples of stream `name` of the log at `path`.
inline Samples samples_named(const std::string& path, const std::string& name) {
  auto c = inspect_log(path);
  EXPECT_TRUE(c) << c.error().message;
  if (!c) return {};
  return read_samples(path, stream_named(*c, name));
}

}  // namespace triax::io::log_test
