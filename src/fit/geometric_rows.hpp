// One sample's geometric residual and its gradient row, for the magnetometer's ml fit
// (mag_ml.cpp), and the same for two samples at once. Internal header.
//
// With x = h - b and y = U x (U upper triangular, the model's matrix):
//   r = |x| (1 - H / |y|),   dr/dU_jk = H |x| y_j x_k / |y|^3,
//   dr/db = -(x / |x|) (1 - H / |y|) - H |x| U^T y / |y|^3.
#pragma once

#include <Eigen/Core>

#include "../core/lanes4.hpp"
#include "triax/core/mag_model.hpp"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace triax::detail {

// Sample i's residual into r and, when J is not null, its gradient over q = (the model's
// matrix parameters, b) as J's row i; m: the number of matrix parameters.
inline void row_of_sample(const Eigen::Vector3d& h, double H, MagModel model, const Eigen::Matrix3d& U,
                          const Eigen::Vector3d& b, int m, double& r, Eigen::MatrixXd* J, Eigen::Index i) {
  const Eigen::Vector3d x = h - b;
  const Eigen::Vector3d y = U * x;
  const double nx = x.norm(), ny = y.norm();
  r = nx * (1 - H / ny);
  if (!J) return;
  const double c = H * nx / (ny * ny * ny);
  const Eigen::Vector3d cy = c * y;
  const double dU[6] = {cy[0] * x[0], cy[0] * x[1], cy[0] * x[2], cy[1] * x[1], cy[1] * x[2], cy[2] * x[2]};
  auto row = J->row(i);
  if (model == MagModel::full) {
    for (int k = 0; k < 6; ++k) row[k] = dU[k];
  } else if (model == MagModel::diagonal) {
    row[0] = dU[0], row[1] = dU[3], row[2] = dU[5];
  } else {
    row[0] = dU[0] + dU[3] + dU[5];
  }
  const double along = nx > 0 ? -(1 - H / ny) / nx : 0.0;
  row.segment<3>(m) = along * x - U.transpose() * cy;
}

#if defined(__SSE2__)
// Samples i and i + 1 (h0, h1: their x, y, z) as row_of_sample does each:
// lane by lane the same products, sums (in the same order), square roots and divisions,
// which packed are IEEE's as the scalar ones are, so the same bits; the two samples' chains
// of square root and division then overlap instead of waiting one on the other.
inline void rows_of_two_samples(const double* h0, const double* h1, double H, MagModel model, const Eigen::Matrix3d& U,
                                const Eigen::Vector3d& b, int m, double* r, Eigen::MatrixXd& J, Eigen::Index i) {
  const auto pair = [](double first, double second) { return _mm_set_pd(second, first); };
  const auto all = [](double v) { return _mm_set1_pd(v); };
  const auto mul = [](__m128d a, __m128d c) { return _mm_mul_pd(a, c); };
  const auto add = [](__m128d a, __m128d c) { return _mm_add_pd(a, c); };
  const auto sub = [](__m128d a, __m128d c) { return _mm_sub_pd(a, c); };
  const __m128d x[3] = {sub(pair(h0[0], h1[0]), all(b[0])), sub(pair(h0[1], h1[1]), all(b[1])),
                        sub(pair(h0[2], h1[2]), all(b[2]))};
  // y = U x, each entry ((U_k0 x_0 + U_k1 x_1) + U_k2 x_2), as Eigen's product sums it.
  __m128d y[3];
  for (int k = 0; k < 3; ++k) {
    y[k] = add(add(mul(all(U(k, 0)), x[0]), mul(all(U(k, 1)), x[1])), mul(all(U(k, 2)), x[2]));
  }
  const __m128d nx = _mm_sqrt_pd(add(add(mul(x[0], x[0]), mul(x[1], x[1])), mul(x[2], x[2])));
  const __m128d ny = _mm_sqrt_pd(add(add(mul(y[0], y[0]), mul(y[1], y[1])), mul(y[2], y[2])));
  const __m128d one_less = sub(all(1.0), _mm_div_pd(all(H), ny));  // 1 - H / |y|
  _mm_storel_pd(r + i, mul(nx, one_less));
  _mm_storeh_pd(r + i + 1, mul(nx, one_less));
  const __m128d c = _mm_div_pd(mul(all(H), nx), mul(mul(ny, ny), ny));
  const __m128d cy[3] = {mul(c, y[0]), mul(c, y[1]), mul(c, y[2])};
  double* const column = J.data();
  const Eigen::Index rows = J.rows();
  const auto put = [&](int k, __m128d v) {
    _mm_storel_pd(column + k * rows + i, v);
    _mm_storeh_pd(column + k * rows + i + 1, v);
  };
  const __m128d dU[6] = {mul(cy[0], x[0]), mul(cy[0], x[1]), mul(cy[0], x[2]),
                         mul(cy[1], x[1]), mul(cy[1], x[2]), mul(cy[2], x[2])};
  if (model == MagModel::full) {
    for (int k = 0; k < 6; ++k) put(k, dU[k]);
  } else if (model == MagModel::diagonal) {
    put(0, dU[0]), put(1, dU[3]), put(2, dU[5]);
  } else {
    put(0, add(add(dU[0], dU[3]), dU[5]));
  }
  // -(1 - H / |y|) / |x| where |x| > 0, else 0.
  const __m128d negated = _mm_xor_pd(one_less, all(-0.0));
  const __m128d along = _mm_and_pd(_mm_cmpgt_pd(nx, _mm_setzero_pd()), _mm_div_pd(negated, nx));
  for (int k = 0; k < 3; ++k) {
    // (U^T cy)_k = ((U_0k cy_0 + U_1k cy_1) + U_2k cy_2)
    const __m128d back = add(add(mul(all(U(0, k)), cy[0]), mul(all(U(1, k)), cy[1])), mul(all(U(2, k)), cy[2]));
    put(m + k, sub(mul(along, x[k]), back));
  }
}

// The packed operations of rows_of_four_samples (a lambda would not take its target).
#define TRIAX_AVX2 __attribute__((target("avx2")))
TRIAX_AVX2 inline __m256d all4(double v) { return _mm256_set1_pd(v); }
TRIAX_AVX2 inline __m256d mul4(__m256d a, __m256d c) { return _mm256_mul_pd(a, c); }
TRIAX_AVX2 inline __m256d add4(__m256d a, __m256d c) { return _mm256_add_pd(a, c); }
TRIAX_AVX2 inline __m256d sub4(__m256d a, __m256d c) { return _mm256_sub_pd(a, c); }

// Samples i .. i + 3 (h: sample i's x, y, z; each next one `stride` further) as
// rows_of_two_samples does two: lane by lane the same operations in the same order, so the
// same bits. target("avx2") without "fma": the compiler cannot fuse a multiply into an add.
TRIAX_AVX2 inline void rows_of_four_samples(const double* h, Eigen::Index stride, double H, MagModel model,
                                            const Eigen::Matrix3d& U, const Eigen::Vector3d& b, int m, double* r,
                                            Eigen::MatrixXd& J, Eigen::Index i) {
  __m256d x[3];
  for (int k = 0; k < 3; ++k) {
    x[k] = sub4(_mm256_set_pd(h[3 * stride + k], h[2 * stride + k], h[stride + k], h[k]), all4(b[k]));
  }
  __m256d y[3];
  // Every row (0 + 1) + 2, as rows_of_two_samples sums them.
  for (int k = 0; k < 3; ++k) y[k] = lanes4::combine(U(k, 0), U(k, 1), U(k, 2), x);
  const __m256d nx = lanes4::norm(x), ny = lanes4::norm(y);
  const __m256d one_less = sub4(all4(1.0), _mm256_div_pd(all4(H), ny));  // 1 - H / |y|
  _mm256_storeu_pd(r + i, mul4(nx, one_less));
  const __m256d c = _mm256_div_pd(mul4(all4(H), nx), mul4(mul4(ny, ny), ny));
  const __m256d cy[3] = {mul4(c, y[0]), mul4(c, y[1]), mul4(c, y[2])};
  double* const row = J.data() + i;  // column k's entry of sample i at row[k * J.rows()]
  const Eigen::Index rows = J.rows();
  const __m256d dU[6] = {mul4(cy[0], x[0]), mul4(cy[0], x[1]), mul4(cy[0], x[2]),
                         mul4(cy[1], x[1]), mul4(cy[1], x[2]), mul4(cy[2], x[2])};
  if (model == MagModel::full) {
    for (int k = 0; k < 6; ++k) _mm256_storeu_pd(row + k * rows, dU[k]);
  } else if (model == MagModel::diagonal) {
    _mm256_storeu_pd(row, dU[0]);
    _mm256_storeu_pd(row + rows, dU[3]);
    _mm256_storeu_pd(row + 2 * rows, dU[5]);
  } else {
    _mm256_storeu_pd(row, add4(add4(dU[0], dU[3]), dU[5]));
  }
  // -(1 - H / |y|) / |x| where |x| > 0, else 0.
  const __m256d negated = _mm256_xor_pd(one_less, all4(-0.0));
  const __m256d along = _mm256_and_pd(_mm256_cmp_pd(nx, _mm256_setzero_pd(), _CMP_GT_OQ), _mm256_div_pd(negated, nx));
  for (int k = 0; k < 3; ++k) {
    const __m256d back = lanes4::combine(U(0, k), U(1, k), U(2, k), cy);  // (U^T cy)_k
    _mm256_storeu_pd(row + (m + k) * rows, sub4(mul4(along, x[k]), back));
  }
}
#undef TRIAX_AVX2
#endif

}  // namespace triax::detail
