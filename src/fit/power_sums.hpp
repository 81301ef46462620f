// li's power sums over a block of 256 samples' powers (quadric_scatter.cpp), for each (a, b)
// the C sums of u^a v^b w^c, c < C. Internal header: the kernels are tested one by one.
#pragma once

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "../core/has_avx2.hpp"

namespace triax::detail {

// The sum of the 256 values f(t) in the order Eigen's .sum() of a 256-long fixed array adds
// them with SSE2 (two packet accumulators over t = 4k, 4k + 1 and 4k + 2, 4k + 3, added, then
// the two lanes): what the power sums were first taken as, so that these are the same bits.
// For each (a, b) every c's sum in one pass, uv = u^a v^b formed as it goes, instead of an
// array of uv and a pass of loads and adds for each c: half the instructions.
#if defined(__SSE2__)
template <int C>
inline void power_sums_sse2(const double* pu, const double* pv, const double* const* pw, double* out) {
  __m128d r0[C], r1[C];
  {
    const __m128d uv0 = _mm_mul_pd(_mm_load_pd(pu), _mm_load_pd(pv));
    const __m128d uv1 = _mm_mul_pd(_mm_load_pd(pu + 2), _mm_load_pd(pv + 2));
    for (int c = 0; c < C; ++c) {
      r0[c] = _mm_mul_pd(uv0, _mm_load_pd(pw[c]));
      r1[c] = _mm_mul_pd(uv1, _mm_load_pd(pw[c] + 2));
    }
  }
  for (int t = 4; t < 256; t += 4) {
    const __m128d uv0 = _mm_mul_pd(_mm_load_pd(pu + t), _mm_load_pd(pv + t));
    const __m128d uv1 = _mm_mul_pd(_mm_load_pd(pu + t + 2), _mm_load_pd(pv + t + 2));
    for (int c = 0; c < C; ++c) {
      r0[c] = _mm_add_pd(r0[c], _mm_mul_pd(uv0, _mm_load_pd(pw[c] + t)));
      r1[c] = _mm_add_pd(r1[c], _mm_mul_pd(uv1, _mm_load_pd(pw[c] + t + 2)));
    }
  }
  for (int c = 0; c < C; ++c) {
    const __m128d r = _mm_add_pd(r0[c], r1[c]);
    out[c] = _mm_cvtsd_f64(_mm_add_sd(r, _mm_unpackhi_pd(r, r)));
  }
}

// The same sums four values at a time where the processor has AVX2: lanes 0, 1 are the first
// SSE2 accumulator's, lanes 2, 3 the second's, so each lane adds what it added.
template <int C>
__attribute__((target("avx2"))) inline void power_sums_avx2(const double* pu, const double* pv, const double* const* pw,
                                                            double* out) {
  __m256d r[C];
  {
    const __m256d uv = _mm256_mul_pd(_mm256_loadu_pd(pu), _mm256_loadu_pd(pv));
    for (int c = 0; c < C; ++c) r[c] = _mm256_mul_pd(uv, _mm256_loadu_pd(pw[c]));
  }
  for (int t = 4; t < 256; t += 4) {
    const __m256d uv = _mm256_mul_pd(_mm256_loadu_pd(pu + t), _mm256_loadu_pd(pv + t));
    for (int c = 0; c < C; ++c) r[c] = _mm256_add_pd(r[c], _mm256_mul_pd(uv, _mm256_loadu_pd(pw[c] + t)));
  }
  for (int c = 0; c < C; ++c) {
    const __m128d h = _mm_add_pd(_mm256_castpd256_pd128(r[c]), _mm256_extractf128_pd(r[c], 1));
    out[c] = _mm_cvtsd_f64(_mm_add_sd(h, _mm_unpackhi_pd(h, h)));
  }
}

// The C sums of one (a, b) over a block.
template <int C>
void power_sums_of_block(const double* pu, const double* pv, const double* const* pw, double* out) {
  if (has_avx2()) {
    power_sums_avx2<C>(pu, pv, pw, out);
  } else {
    power_sums_sse2<C>(pu, pv, pw, out);
  }
}
#endif

}  // namespace triax::detail
