#include "still_cosines.hpp"

#include <algorithm>

#include "../core/lanes4.hpp"

namespace triax::detail {
namespace {

void cosines_each(const Samples& acc, const Samples& mag, const StillSamples& still, const Eigen::Matrix3d& S,
                  const Eigen::Vector3d& b, std::size_t first, std::size_t n, double* cosine, bool* usable) {
  for (std::size_t t = 0; t < n; ++t) {
    const std::size_t k = first + t;
    const Eigen::Index i = still.index[k];
    const Eigen::Vector3d h = S * (mag.col(i) - b);
    const double a = still.gravity_norm[k], norm = h.norm();
    usable[t] = norm > 0;
    cosine[t] = usable[t] ? std::clamp(still.gravity(acc, i).dot(h) / (a * norm), -1.0, 1.0) : 1.0;
  }
}

#if defined(__SSE2__)
// How many were done, four at a time (the rest, fewer than four, are left; returned, not
// passed on in a tail call, so that the compiler's vzeroupper comes first). target("avx2")
// without "fma": no multiply is fused into an add.
__attribute__((target("avx2"))) std::size_t cosines_avx2(const Samples& acc, const Samples& mag,
                                                         const StillSamples& still, const Eigen::Matrix3d& S,
                                                         const Eigen::Vector3d& b, std::size_t first, std::size_t n,
                                                         double* cosine, bool* usable) {
  const __m256d minus_one = _mm256_set1_pd(-1.0), one = _mm256_set1_pd(1.0), zero = _mm256_setzero_pd();
  std::size_t t = 0;
  for (; t + 4 <= n; t += 4) {
    alignas(32) double x[3][4], g[3][4];
    for (int l = 0; l < 4; ++l) {
      const Eigen::Index i = still.index[first + t + static_cast<std::size_t>(l)];
      const Eigen::Vector3d gravity = still.gravity(acc, i);
      for (int k = 0; k < 3; ++k) x[k][l] = mag(k, i) - b[k], g[k][l] = gravity[k];
    }
    __m256d xs[3], gs[3];
    for (int k = 0; k < 3; ++k) xs[k] = _mm256_load_pd(x[k]), gs[k] = _mm256_load_pd(g[k]);
    __m256d h[3];
    lanes4::product(S, xs, h);
    const __m256d norm = lanes4::norm(h), dot = lanes4::dot(gs, h);
    const __m256d a = _mm256_loadu_pd(still.gravity_norm.data() + first + t);
    // std::clamp(v, -1, 1): max, then min, with v second (a NaN, where it is, stays).
    const __m256d clamped = _mm256_min_pd(one, _mm256_max_pd(minus_one, _mm256_div_pd(dot, _mm256_mul_pd(a, norm))));
    const __m256d has = _mm256_cmp_pd(norm, zero, _CMP_GT_OQ);
    _mm256_storeu_pd(cosine + t, _mm256_blendv_pd(one, clamped, has));
    const int mask = _mm256_movemask_pd(has);
    for (int l = 0; l < 4; ++l) usable[t + static_cast<std::size_t>(l)] = (mask >> l) & 1;
  }
  return t;
}
#endif

}  // namespace

void still_cosines(const Samples& acc, const Samples& mag, const StillSamples& still, const Eigen::Matrix3d& S,
                   const Eigen::Vector3d& b, std::size_t first, std::size_t n, double* cosine, bool* usable,
                   bool avx2) {
  std::size_t done = 0;
#if defined(__SSE2__)
  if (avx2) done = cosines_avx2(acc, mag, still, S, b, first, n, cosine, usable);
#else
  (void)avx2;
#endif
  cosines_each(acc, mag, still, S, b, first + done, n - done, cosine + done, usable + done);
}

}  // namespace triax::detail
