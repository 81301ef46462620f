#include "gravity_norms.hpp"

#include "../core/has_avx2.hpp"
#include "../core/lanes4.hpp"

namespace triax::detail {
namespace {

#if defined(__SSE2__)
// How many were done, four at a time (the rest are left; returned, not passed on in a tail
// call, so that the compiler's vzeroupper comes first). target("avx2") without "fma".
__attribute__((target("avx2"))) Eigen::Index norms_avx2(const Samples& acc, const StillSamples& search,
                                                        Eigen::Index first, Eigen::Index n, double* norm) {
  const Eigen::Matrix3d& A = search.A_g;
  Eigen::Index t = 0;
  for (; t + 4 <= n; t += 4) {
    __m256d d[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Index i = first + t;
      d[k] = _mm256_sub_pd(_mm256_set_pd(acc(k, i + 3), acc(k, i + 2), acc(k, i + 1), acc(k, i)),
                           _mm256_set1_pd(search.b_g[k]));
    }
    __m256d g[3];
    lanes4::product(A, d, g);
    _mm256_storeu_pd(norm + t, lanes4::norm(g));
  }
  return t;
}
#endif

}  // namespace

void gravity_norms(const Samples& acc, const StillSamples& search, Eigen::Index first, Eigen::Index n, double* norm,
                   bool avx2) {
  Eigen::Index done = 0;
#if defined(__SSE2__)
  if (avx2) done = norms_avx2(acc, search, first, n, norm);
#else
  (void)avx2;
#endif
  for (Eigen::Index t = done; t < n; ++t) norm[t] = search.gravity(acc, first + t).norm();
}

void gravity_norms(const Samples& acc, const StillSamples& search, Eigen::Index first, Eigen::Index n, double* norm) {
  gravity_norms(acc, search, first, n, norm, has_avx2());
}

}  // namespace triax::detail
