// Eigen's 3-vector arithmetic on four samples at once (each coordinate one register of four
// lanes), in the order Eigen sums it, so that a four-at-a-time kernel gives the bits of its
// one-at-a-time twin. AVX2 by target attribute, multiplies and adds never fused. Internal
// header, for the kernels chosen at run time (has_avx2.hpp).
#pragma once

#if defined(__SSE2__)
#include <immintrin.h>

#include <Eigen/Core>

namespace triax::detail::lanes4 {

#define TRIAX_AVX2 __attribute__((target("avx2")))

TRIAX_AVX2 inline __m256d times(double s, __m256d v) { return _mm256_mul_pd(_mm256_set1_pd(s), v); }

// (a0 v0 + a1 v1) + a2 v2.
TRIAX_AVX2 inline __m256d combine(double a0, double a1, double a2, const __m256d* v) {
  return _mm256_add_pd(_mm256_add_pd(times(a0, v[0]), times(a1, v[1])), times(a2, v[2]));
}

// A v, A column-major as Eigen's Matrix3d: its first two rows summed (0 + 1) + 2 (packed),
// its third 0 + (1 + 2) (a scalar redux).
TRIAX_AVX2 inline void product(const Eigen::Matrix3d& A, const __m256d* v, __m256d* out) {
  for (int k = 0; k < 2; ++k) out[k] = combine(A(k, 0), A(k, 1), A(k, 2), v);
  out[2] = _mm256_add_pd(times(A(2, 0), v[0]), _mm256_add_pd(times(A(2, 1), v[1]), times(A(2, 2), v[2])));
}

// a . b, (0 + 1) + 2, as Eigen's dot and squaredNorm.
TRIAX_AVX2 inline __m256d dot(const __m256d* a, const __m256d* b) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a[0], b[0]), _mm256_mul_pd(a[1], b[1])), _mm256_mul_pd(a[2], b[2]));
}

TRIAX_AVX2 inline __m256d norm(const __m256d* v) { return _mm256_sqrt_pd(dot(v, v)); }

#undef TRIAX_AVX2

}  // namespace triax::detail::lanes4
#endif
