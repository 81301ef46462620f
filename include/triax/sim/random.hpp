// A seeded generator with the same output on every platform (xoshiro256**, seeded by
// splitmix64; normals by the polar method), unlike std::normal_distribution.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

#include "triax/core/splitmix.hpp"

namespace triax::sim {

class Random {
 public:
  explicit Random(std::uint64_t seed) {
    for (auto& word : state_) {
      word = splitmix64(seed);
      seed += kSplitmixIncrement;
    }
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(state_[1] * 5, 7) * 9;
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  // In [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

  Eigen::Vector3d normal3(double sigma) { return {sigma * normal(), sigma * normal(), sigma * normal()}; }

  Eigen::Vector3d unit_vector() {
    Eigen::Vector3d v;
    do {
      v = normal3(1.0);
    } while (v.norm() < 1e-6);
    return v.normalized();
  }

  // Uniform over SO(3): a normalised 4-D Gaussian.
  Eigen::Quaterniond rotation() {
    Eigen::Vector4d q;
    do {
      q = {normal(), normal(), normal(), normal()};
    } while (q.norm() < 1e-6);
    q.normalize();
    return Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t state_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace triax::sim
