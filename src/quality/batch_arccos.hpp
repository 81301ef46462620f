// The arccosines of many values at once, for the check of the angle between gravity and the
// field: an arccosine for each of 10^5 still samples and each calibration, where std::acos,
// a call a value with its own branches, was most of the check. Internal header.
//
// acos from asin(s) for s in [0, 1/2]: s = |x| up to 1/2 (acos x = pi/2 -+ asin |x|), and
// s = sqrt((1 - |x|) / 2) above it (acos |x| = 2 asin s, pi - that for x < 0), where
// 1 - |x| is exact. asin(s) = s + s z P(z), z = s^2, with P the Taylor series of degree 60
// economized to degree 12 (scripts/arcsine_polynomial.py: within 1.5e-17 of P). Within
// 1 ulp of std::acos (a test holds it to that). Four at a time where the processor has AVX2
// (both regions computed and one chosen), else one at a time: the same operations
// (multiplies and adds never fused), so the same bits on every x86-64 processor.
#pragma once

#include <cstddef>

namespace triax::detail {

// out[i] = acos(c[i]) for c[i] in [-1, 1] (NaN outside). `avx2`: four at a time (where the
// processor has it; the same bits).
void batch_arccos(const double* c, double* out, std::size_t n, bool avx2);
void batch_arccos(const double* c, double* out, std::size_t n);

}  // namespace triax::detail
