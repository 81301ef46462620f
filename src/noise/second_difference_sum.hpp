// The inner loop of the overlapping Allan deviation: sum_i (s2_i - 2 s1_i + s0_i)^2.
#pragma once

#include <cstddef>

namespace triax {

// Eight lanes of four accumulators each, in a fixed order: the same sum on every machine
// (the build does not contract a * b + c into one rounding), compiled for AVX-512 and AVX2
// beside the baseline and chosen at load time where the compiler can.
double second_difference_sum(const double* s0, const double* s1, const double* s2, std::size_t n);

}  // namespace triax
