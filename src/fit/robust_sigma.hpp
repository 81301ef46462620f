// The robust spread of residuals: 1.4826 x their median absolute value, which is sigma for
// Gaussian noise and blind to outliers. Internal header, shared by the fits.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "../quality/kth_smallest.hpp"

namespace triax::detail {

// The median found by counting (the same value nth_element puts there, without its
// mispredicted comparisons: a fit takes a dozen of these over 2 x 10^4 residuals).
inline double robust_sigma(std::vector<double> r) {
  if (r.empty()) return NAN;  // no residual, no spread
  for (double& v : r) v = std::abs(v);
  return 1.4826 * kth_smallest_nonnegative(r, r.size() / 2);
}

inline double robust_sigma(const Eigen::VectorXd& r) {
  return robust_sigma(std::vector<double>(r.data(), r.data() + r.size()));
}

}  // namespace triax::detail
