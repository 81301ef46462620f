#include "batch_arccos.hpp"

#include <algorithm>
#include <cmath>

#include "../core/has_avx2.hpp"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace triax::detail {
namespace {

// P(z), z in [0, 1/4], low degree first (scripts/arcsine_polynomial.py).
constexpr double kP[13] = {0.16666666666666669,  0.0749999999999834,   0.04464285714653523, 0.03038194412500875,
                           0.022372173467043486, 0.017352380709839098, 0.01397138708310213, 0.011477517005507167,
                           0.01033337215296726,  0.005413184483715509, 0.01751883397953867, -0.015032162599250314,
                           0.028878362746452394};

// One value at a time: the same operations as each lane of the AVX2 path.
void arccos_each(const double* c, double* out, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const double x = c[i], ax = std::abs(x);
    const bool big = ax > 0.5;
    const double z = big ? (1.0 - ax) * 0.5 : ax * ax;
    const double s = big ? std::sqrt(z) : ax;
    double p = kP[12];
    for (int k = 11; k >= 0; --k) p = p * z + kP[k];
    const double r = s + s * (z * p);  // asin(s)
    const bool negative = x < 0.0;
    out[i] = big ? (negative ? M_PI - 2.0 * r : 2.0 * r) : (negative ? M_PI_2 + r : M_PI_2 - r);
  }
}

#if defined(__SSE2__)
// target("avx2") without "fma": the compiler cannot fuse a multiply into an add.
// The values four at a time; how many were done (the rest, fewer than four, are left).
__attribute__((target("avx2"))) std::size_t arccos_avx2(const double* c, double* out, std::size_t n) {
  const __m256d half = _mm256_set1_pd(0.5), one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0);
  const __m256d zero = _mm256_setzero_pd(), sign = _mm256_set1_pd(-0.0);
  const __m256d pi = _mm256_set1_pd(M_PI), half_pi = _mm256_set1_pd(M_PI_2);
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m256d x = _mm256_loadu_pd(c + i);
    const __m256d ax = _mm256_andnot_pd(sign, x);
    const __m256d big = _mm256_cmp_pd(ax, half, _CMP_GT_OQ);
    const __m256d z = _mm256_blendv_pd(_mm256_mul_pd(ax, ax), _mm256_mul_pd(_mm256_sub_pd(one, ax), half), big);
    const __m256d s = _mm256_blendv_pd(ax, _mm256_sqrt_pd(z), big);
    __m256d p = _mm256_set1_pd(kP[12]);
    for (int k = 11; k >= 0; --k) p = _mm256_add_pd(_mm256_mul_pd(p, z), _mm256_set1_pd(kP[k]));
    const __m256d r = _mm256_add_pd(s, _mm256_mul_pd(s, _mm256_mul_pd(z, p)));
    const __m256d negative = _mm256_cmp_pd(x, zero, _CMP_LT_OQ);
    const __m256d twice = _mm256_mul_pd(two, r);
    const __m256d above = _mm256_blendv_pd(twice, _mm256_sub_pd(pi, twice), negative);
    const __m256d below = _mm256_blendv_pd(_mm256_sub_pd(half_pi, r), _mm256_add_pd(half_pi, r), negative);
    _mm256_storeu_pd(out + i, _mm256_blendv_pd(below, above, big));
  }
  // Returned, not passed on in a tail call: a call out of here without the compiler's
  // vzeroupper left the upper halves dirty, and the SSE code after it ran at half speed.
  return i;
}
#endif

}  // namespace

void batch_arccos(const double* c, double* out, std::size_t n, bool avx2) {
#if defined(__SSE2__)
  if (avx2) {
    const std::size_t done = arccos_avx2(c, out, n);
    arccos_each(c + done, out + done, n - done);
    return;
  }
#else
  (void)avx2;
#endif
  arccos_each(c, out, n);
}

void batch_arccos(const double* c, double* out, std::size_t n) { batch_arccos(c, out, n, has_avx2()); }

}  // namespace triax::detail
