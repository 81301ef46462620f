#include "normal_equations.hpp"

#include <algorithm>
#include <array>
#include <utility>
#include <vector>

#include "../core/has_avx2.hpp"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace triax::detail {
namespace {

constexpr int kLanes = 4;
constexpr int kGroup = 8;             // dots sharing one pass over x's rows
constexpr Eigen::Index kRows = 1024;  // rows a pass: 8 KB a column

// lanes[4 k + l] += x[i] * y[k][i] for the rows i = 4 t + l < count (a multiple of 4), for
// each of the K dots.
template <int K>
void accumulate_scalar(const double* x, const double* const* y, Eigen::Index count, double* lanes) {
  for (Eigen::Index i = 0; i < count; i += kLanes) {
    for (int k = 0; k < K; ++k) {
      for (int l = 0; l < kLanes; ++l) {
        const volatile double product = x[i + l] * y[k][i + l];  // never fused into the add
        lanes[kLanes * k + l] += product;
      }
    }
  }
}

#if defined(__SSE2__)
template <int K>
void accumulate_sse2(const double* x, const double* const* y, Eigen::Index count, double* lanes) {
  __m128d low[K], high[K];
  for (int k = 0; k < K; ++k) {
    low[k] = _mm_loadu_pd(lanes + kLanes * k);
    high[k] = _mm_loadu_pd(lanes + kLanes * k + 2);
  }
  for (Eigen::Index i = 0; i < count; i += kLanes) {
    const __m128d x0 = _mm_loadu_pd(x + i), x1 = _mm_loadu_pd(x + i + 2);
    for (int k = 0; k < K; ++k) {
      low[k] = _mm_add_pd(low[k], _mm_mul_pd(x0, _mm_loadu_pd(y[k] + i)));
      high[k] = _mm_add_pd(high[k], _mm_mul_pd(x1, _mm_loadu_pd(y[k] + i + 2)));
    }
  }
  for (int k = 0; k < K; ++k) {
    _mm_storeu_pd(lanes + kLanes * k, low[k]);
    _mm_storeu_pd(lanes + kLanes * k + 2, high[k]);
  }
}

// target("avx2") without "fma": the compiler cannot fuse the multiply into the add.
template <int K>
__attribute__((target("avx2"))) void accumulate_avx2(const double* x, const double* const* y, Eigen::Index count,
                                                     double* lanes) {
  __m256d sum[K];
  for (int k = 0; k < K; ++k) sum[k] = _mm256_loadu_pd(lanes + kLanes * k);
  for (Eigen::Index i = 0; i < count; i += kLanes) {
    const __m256d xi = _mm256_loadu_pd(x + i);
    for (int k = 0; k < K; ++k) sum[k] = _mm256_add_pd(sum[k], _mm256_mul_pd(xi, _mm256_loadu_pd(y[k] + i)));
  }
  for (int k = 0; k < K; ++k) _mm256_storeu_pd(lanes + kLanes * k, sum[k]);
}
#endif

using Kernel = void (*)(const double*, const double* const*, Eigen::Index, double*);

template <int... K>
constexpr std::array<Kernel, sizeof...(K)> scalar_kernels(std::integer_sequence<int, K...>) {
  return {accumulate_scalar<K + 1>...};
}
#if defined(__SSE2__)
template <int... K>
constexpr std::array<Kernel, sizeof...(K)> sse2_kernels(std::integer_sequence<int, K...>) {
  return {accumulate_sse2<K + 1>...};
}
template <int... K>
constexpr std::array<Kernel, sizeof...(K)> avx2_kernels(std::integer_sequence<int, K...>) {
  return {accumulate_avx2<K + 1>...};
}
#endif

// The kernels for 1..kGroup dots.
std::array<Kernel, kGroup> kernels(bool avx2) {
  const auto groups = std::make_integer_sequence<int, kGroup>{};
#if defined(__SSE2__)
  return avx2 ? avx2_kernels(groups) : sse2_kernels(groups);
#else
  (void)avx2;
  return scalar_kernels(groups);
#endif
}

// Dot products x_a . y_b of columns, summed in the four lanes' order pass by pass: for each
// a its partners b, in groups of up to kGroup that share one pass over x_a.
class ColumnDots {
 public:
  ColumnDots(const std::vector<std::vector<int>>& partners, bool avx2) : kernel_(kernels(avx2)) {
    for (std::size_t a = 0; a < partners.size(); ++a) {
      const auto& p = partners[a];
      for (std::size_t from = 0; from < p.size(); from += kGroup) {
        const std::size_t count = std::min<std::size_t>(kGroup, p.size() - from);
        groups_.push_back({static_cast<int>(a),
                           std::vector<int>(p.begin() + static_cast<std::ptrdiff_t>(from),
                                            p.begin() + static_cast<std::ptrdiff_t>(from + count)),
                           dots_});
        dots_ += count;
      }
    }
    lanes_.assign(kLanes * dots_, 0.0);
  }

  // The next `count` rows (a multiple of 4): x[a] and y[b] point at their first.
  void add(const double* const* x, const double* const* y, Eigen::Index count) {
    for (const Group& g : groups_) {
      const double* partner[kGroup];
      for (std::size_t k = 0; k < g.partners.size(); ++k) partner[k] = y[g.partners[k]];
      kernel_[g.partners.size() - 1](x[g.a], partner, count, lanes_.data() + kLanes * g.first_dot);
    }
  }

  // Each sum: f(a, b, x_a . y_b).
  template <class F>
  void for_each(F f) const {
    for (const Group& g : groups_) {
      for (std::size_t k = 0; k < g.partners.size(); ++k) {
        const double* l = lanes_.data() + kLanes * (g.first_dot + k);
        f(g.a, g.partners[k], (l[0] + l[2]) + (l[1] + l[3]));
      }
    }
  }

 private:
  struct Group {
    int a;
    std::vector<int> partners;
    std::size_t first_dot;  // its lanes start at 4 * first_dot
  };
  std::array<Kernel, kGroup> kernel_;
  std::vector<Group> groups_;
  std::size_t dots_ = 0;
  std::vector<double> lanes_;
};

// Rows [0, rows) of the columns in passes of kRows (the last rows padded with zeros to fill
// the four lanes: 0 * 0 adds nothing): fill(first, count, x, y) points x and y at the
// pass's rows, then the dots take them.
template <class Fill>
void over_rows(Eigen::Index rows, std::size_t columns, ColumnDots& dots, Fill fill) {
  std::vector<const double*> x(columns), y(columns);
  const Eigen::Index whole = rows - rows % kLanes;
  for (Eigen::Index first = 0; first < whole; first += kRows) {
    const Eigen::Index count = std::min(kRows, whole - first);
    fill(first, count, x.data(), y.data());
    dots.add(x.data(), y.data(), count);
  }
  if (whole < rows) {
    fill(whole, rows - whole, x.data(), y.data());
    // Copies of the last rows with zeros after them.
    std::vector<double> tail(2 * columns * kLanes, 0.0);
    for (std::size_t k = 0; k < columns; ++k) {
      double* tx = tail.data() + 2 * k * kLanes;
      double* ty = tx + kLanes;
      std::copy(x[k], x[k] + (rows - whole), tx);
      std::copy(y[k], y[k] + (rows - whole), ty);
      x[k] = tx, y[k] = ty;
    }
    dots.add(x.data(), y.data(), kLanes);
  }
}

}  // namespace

void normal_equations(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, Eigen::MatrixXd& JtJ, Eigen::VectorXd& Jtr,
                      bool avx2) {
  const int n = static_cast<int>(J.cols());
  // Column n is r.
  std::vector<std::vector<int>> partners(static_cast<std::size_t>(n));
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b <= a; ++b) partners[static_cast<std::size_t>(a)].push_back(b);
    partners[static_cast<std::size_t>(a)].push_back(n);
  }
  ColumnDots dots(partners, avx2);
  over_rows(J.rows(), static_cast<std::size_t>(n) + 1, dots,
            [&](Eigen::Index first, Eigen::Index, const double** x, const double** y) {
              for (int k = 0; k < n; ++k) x[k] = y[k] = J.col(k).data() + first;
              x[n] = y[n] = r.data() + first;
            });
  JtJ.resize(n, n);
  Jtr.resize(n);
  dots.for_each([&](int a, int b, double sum) {
    if (b == n) {
      Jtr[a] = sum;
    } else {
      JtJ(a, b) = JtJ(b, a) = sum;
    }
  });
}

void normal_equations(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, Eigen::MatrixXd& JtJ, Eigen::VectorXd& Jtr) {
  normal_equations(J, r, JtJ, Jtr, has_avx2());
}

void weighted_gram(const Eigen::MatrixXd& J, const Eigen::VectorXd& w, Eigen::MatrixXd& gram, bool avx2) {
  const int n = static_cast<int>(J.cols());
  std::vector<std::vector<int>> partners(static_cast<std::size_t>(n));
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b <= a; ++b) partners[static_cast<std::size_t>(a)].push_back(b);
  }
  ColumnDots dots(partners, avx2);
  // x_a: w_i J_ia for the pass's rows.
  std::vector<double> weighted(static_cast<std::size_t>(n * kRows));
  over_rows(J.rows(), static_cast<std::size_t>(n), dots,
            [&](Eigen::Index first, Eigen::Index count, const double** x, const double** y) {
              for (int k = 0; k < n; ++k) {
                double* wk = weighted.data() + k * kRows;
                const double* jk = J.col(k).data() + first;
                for (Eigen::Index i = 0; i < count; ++i) wk[i] = w[first + i] * jk[i];
                x[k] = wk;
                y[k] = jk;
              }
            });
  gram.resize(n, n);
  dots.for_each([&](int a, int b, double sum) { gram(a, b) = gram(b, a) = sum; });
}

void weighted_gram(const Eigen::MatrixXd& J, const Eigen::VectorXd& w, Eigen::MatrixXd& gram) {
  weighted_gram(J, w, gram, has_avx2());
}

}  // namespace triax::detail
