// Gravity's norm |A_g (a_i - b_g)| at accelerometer samples first .. first + n - 1, as
// StillSamples::gravity(acc, i).norm() takes it: four samples at a time where the processor
// has AVX2, else one at a time with Eigen's 3-vectors, the same operations in the same
// order (a 3 x 3 product's first two rows summed (0 + 1) + 2, its third 0 + (1 + 2); the
// squares (0 + 1) + 2), so the same bits (a test holds them to it). Every still sample
// search takes one at each of 10^6 samples. Internal header.
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "triax/core/samples.hpp"
#include "triax/quality/gravity_field_angle.hpp"

namespace triax::detail {

void gravity_norms(const Samples& acc, const StillSamples& search, Eigen::Index first, Eigen::Index n, double* norm,
                   bool avx2);
void gravity_norms(const Samples& acc, const StillSamples& search, Eigen::Index first, Eigen::Index n, double* norm);

}  // namespace triax::detail
