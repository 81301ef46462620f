// The robust spread of residuals: 1.4826 x their median absolute value, which is sigma for
// Gaussian noise and blind to outliers. Internal header, shared by the fits.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

namespace triax::detail {

inline double robust_sigma(std::vector<double> r) {
  for (double& v : r) v = std::abs(v);
  std::nth_element(r.begin(), r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2), r.end());
  return 1.4826 * r[r.size() / 2];
}

inline double robust_sigma(const Eigen::VectorXd& r) {
  return robust_sigma(std::vector<double>(r.data(), r.data() + r.size()));
}

}  // namespace triax::detail
