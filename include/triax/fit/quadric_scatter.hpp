// The scatter matrix S = D^T D of the quadric design rows
//   d(x) = [x^2, y^2, z^2, 2yz, 2xz, 2xy, 2x, 2y, 2z, 1]
// accumulated in one streaming pass with memory independent of the number of
// samples. It keeps the 35 power sums of degree <= 4 about a shift (the first sample,
// so raw counts near 32768 lose no precision) and turns them into S for any origin and
// scale afterwards: d((x - o) / s) = D_s T d(x - shift), with T linear in shift - o.
// So mean-centring stays exact with a single pass.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>

#include "triax/core/samples.hpp"

namespace triax {

using Matrix10d = Eigen::Matrix<double, 10, 10>;

class QuadricScatter {
 public:
  void add_sample(const Eigen::Vector3d& x);
  void add(const Samples& x);
  // Combines two partial sums (e.g. from two threads); both must share the shift.
  void merge(const QuadricScatter& other);

  std::size_t count() const { return n_; }
  // The 35 sums of u^i v^j w^k (u = x - the first sample, i + j + k <= 4), i outermost.
  const std::array<double, 35>& power_sums() const { return sums_; }
  Eigen::Vector3d mean() const;
  Eigen::Matrix3d covariance() const;
  // Root mean square of |x - origin|.
  double rms_radius(const Eigen::Vector3d& origin) const;
  // S for the rows d((x - origin) / scale).
  Matrix10d scatter(const Eigen::Vector3d& origin, double scale) const;

 private:
  void start(const Eigen::Vector3d& shift);
  void add_block_range(const Samples& x, Eigen::Index first_col, Eigen::Index end_col);
  double moment(int i, int j, int k) const;

  bool started_ = false;
  Eigen::Vector3d shift_ = Eigen::Vector3d::Zero();
  std::size_t n_ = 0;
  std::array<double, 35> sums_{};  // sum of u^i v^j w^k, i + j + k <= 4, u = x - shift
};

}  // namespace triax
