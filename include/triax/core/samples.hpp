// A read-only view of triaxial samples, one per column: an Eigen::Matrix3Xd, or a Map
// over (N, 3) C-order memory such as a numpy array, without a copy.
#pragma once

#include <Eigen/Core>

namespace triax {
using Samples = Eigen::Ref<const Eigen::Matrix3Xd>;
}  // namespace triax
