// The cosines of the angle between gravity and the calibrated field at a stretch of still
// samples, for gravity_field_angles: h = S (m - b), cos = clamp(g . h / (|g| |h|), -1, 1),
// and whether there is one (a field of norm > 0). Four samples at a time where the
// processor has AVX2, else one at a time with Eigen's 3-vectors: the same operations in
// the same order, so the same bits (a test holds them to it). Eigen sums a 3 x 3 product's
// first two rows as (0 + 1) + 2, packed, and its third as 0 + (1 + 2); a norm and a dot
// product as (0 + 1) + 2. Internal header.
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "triax/core/samples.hpp"
#include "triax/quality/gravity_field_angle.hpp"

namespace triax::detail {

// Still samples [first, first + n) of `still` (columns of acc and mag) under the
// magnetometer's symmetric matrix S and offset b. `avx2`: four at a time (where the
// processor has it).
void still_cosines(const Samples& acc, const Samples& mag, const StillSamples& still, const Eigen::Matrix3d& S,
                   const Eigen::Vector3d& b, std::size_t first, std::size_t n, double* cosine, bool* usable, bool avx2);

}  // namespace triax::detail
