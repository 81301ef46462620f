#include "triax/fit/quadric_scatter.hpp"

#include <cmath>

#include "power_sums.hpp"
#include "triax/core/two_halves.hpp"

namespace triax {
namespace {

// Index of the monomial u^i v^j w^k among the 35 of degree <= 4.
constexpr int monomial_index(int i, int j, int k) {
  int index = 0;
  for (int a = 0; a <= 4; ++a) {
    for (int b = 0; a + b <= 4; ++b) {
      for (int c = 0; a + b + c <= 4; ++c) {
        if (a == i && b == j && c == k) return index;
        ++index;
      }
    }
  }
  return -1;
}

// The design row entries as (coefficient, exponents).
struct Term {
  double coef;
  int i, j, k;
};
constexpr Term kRow[10] = {{1, 2, 0, 0}, {1, 0, 2, 0}, {1, 0, 0, 2}, {2, 0, 1, 1}, {2, 1, 0, 1},
                           {2, 1, 1, 0}, {2, 1, 0, 0}, {2, 0, 1, 0}, {2, 0, 0, 1}, {1, 0, 0, 0}};

}  // namespace

void QuadricScatter::start(const Eigen::Vector3d& shift) {
  started_ = true;
  shift_ = shift;
}

void QuadricScatter::add_sample(const Eigen::Vector3d& x) {
  if (!started_) start(x);
  const Eigen::Vector3d d = x - shift_;
  double pu[5] = {1, d.x(), d.x() * d.x(), 0, 0};
  double pv[5] = {1, d.y(), d.y() * d.y(), 0, 0};
  double pw[5] = {1, d.z(), d.z() * d.z(), 0, 0};
  for (int p = 3; p <= 4; ++p) {
    pu[p] = pu[p - 1] * d.x();
    pv[p] = pv[p - 1] * d.y();
    pw[p] = pw[p - 1] * d.z();
  }
  int index = 0;
  for (int a = 0; a <= 4; ++a) {
    for (int b = 0; a + b <= 4; ++b) {
      const double uv = pu[a] * pv[b];
      for (int c = 0; a + b + c <= 4; ++c) sums_[static_cast<std::size_t>(index++)] += uv * pw[c];
    }
  }
  ++n_;
}

void QuadricScatter::add(const Samples& x) {
  if (x.cols() == 0) return;
  if (!started_) start(x.col(0));
  // Large inputs: the second half on another core, same shift, then merged.
  constexpr Eigen::Index kParallelMin = 200000;
  if (x.cols() >= kParallelMin && second_core()) {
    const Eigen::Index half = x.cols() / 2;
    QuadricScatter other;
    other.start(shift_);
    // Two pieces, each summing into its own scatter.
    on_both_cores([&] { add_block_range(x, 0, half); }, [&] { other.add_block_range(x, half, x.cols()); });
    merge(other);
    return;
  }
  add_block_range(x, 0, x.cols());
}

void QuadricScatter::add_block_range(const Samples& x, Eigen::Index first_col, Eigen::Index end_col) {
  // Blocks of structure-of-arrays powers, each power sum taken over a block with several
  // partial sums (as Eigen's reductions keep them).
  constexpr Eigen::Index kBlock = 256;
  using Row = Eigen::Array<double, 1, kBlock>;
  Row pu[5], pv[5], pw[5];
  pu[0].setOnes();
  pv[0].setOnes();
  pw[0].setOnes();
  for (Eigen::Index first = first_col; first < end_col; first += kBlock) {
    const Eigen::Index m = std::min(kBlock, end_col - first);
    if (m < kBlock) {
      // The tail: zero powers contribute nothing, except to the constant sums.
      for (int p = 1; p < 5; ++p) {
        pu[p].setZero();
        pv[p].setZero();
        pw[p].setZero();
      }
    }
    for (Eigen::Index t = 0; t < m; ++t) {
      pu[1][t] = x(0, first + t) - shift_.x();
      pv[1][t] = x(1, first + t) - shift_.y();
      pw[1][t] = x(2, first + t) - shift_.z();
    }
    for (int p = 2; p < 5; ++p) {
      pu[p] = pu[p - 1] * pu[1];
      pv[p] = pv[p - 1] * pv[1];
      pw[p] = pw[p - 1] * pw[1];
    }
#if defined(__SSE2__)
    const double* pw_data[5] = {pw[0].data(), pw[1].data(), pw[2].data(), pw[3].data(), pw[4].data()};
#endif
    int index = 0;
    for (int a = 0; a <= 4; ++a) {
      for (int b = 0; a + b <= 4; ++b) {
#if defined(__SSE2__)
        static_assert(kBlock == 256, "power_sums_of_block's order is that of 256 values");
        // The kernel for the 5 - a - b sums of this (a, b).
        using Kernel = void (*)(const double*, const double*, const double* const*, double*);
        static constexpr Kernel kSums[5] = {detail::power_sums_of_block<1>, detail::power_sums_of_block<2>,
                                            detail::power_sums_of_block<3>, detail::power_sums_of_block<4>,
                                            detail::power_sums_of_block<5>};
        double sum[5];
        kSums[4 - a - b](pu[a].data(), pv[b].data(), pw_data, sum);
        for (int c = 0; a + b + c <= 4; ++c) {
          sums_[static_cast<std::size_t>(index++)] += (a + b + c == 0) ? static_cast<double>(m) : sum[c];
        }
#else
        const Row uv = pu[a] * pv[b];
        for (int c = 0; a + b + c <= 4; ++c) {
          const double sum = (a + b + c == 0) ? static_cast<double>(m) : (uv * pw[c]).sum();
          sums_[static_cast<std::size_t>(index++)] += sum;
        }
#endif
      }
    }
    n_ += static_cast<std::size_t>(m);
  }
}

void QuadricScatter::merge(const QuadricScatter& other) {
  if (!other.started_) return;
  if (!started_) {
    *this = other;
    return;
  }
  for (std::size_t i = 0; i < sums_.size(); ++i) sums_[i] += other.sums_[i];
  n_ += other.n_;
}

double QuadricScatter::moment(int i, int j, int k) const {
  return sums_[static_cast<std::size_t>(monomial_index(i, j, k))];
}

Eigen::Vector3d QuadricScatter::mean() const {
  if (n_ == 0) return Eigen::Vector3d::Zero();
  const double inv = 1.0 / static_cast<double>(n_);
  return shift_ + Eigen::Vector3d(moment(1, 0, 0), moment(0, 1, 0), moment(0, 0, 1)) * inv;
}

Eigen::Matrix3d QuadricScatter::covariance() const {
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  if (n_ == 0) return c;
  const double inv = 1.0 / static_cast<double>(n_);
  const Eigen::Vector3d m(moment(1, 0, 0) * inv, moment(0, 1, 0) * inv, moment(0, 0, 1) * inv);
  for (int r = 0; r < 3; ++r) {
    for (int s = 0; s < 3; ++s) {
      const int e[3] = {(r == 0) + (s == 0), (r == 1) + (s == 1), (r == 2) + (s == 2)};
      c(r, s) = moment(e[0], e[1], e[2]) * inv - m[r] * m[s];
    }
  }
  return c;
}

double QuadricScatter::rms_radius(const Eigen::Vector3d& origin) const {
  if (n_ == 0) return 0.0;
  const Eigen::Vector3d c = shift_ - origin;  // x - origin = u + c
  const double inv = 1.0 / static_cast<double>(n_);
  double sum = 0;
  const double m1[3] = {moment(1, 0, 0), moment(0, 1, 0), moment(0, 0, 1)};
  const double m2[3] = {moment(2, 0, 0), moment(0, 2, 0), moment(0, 0, 2)};
  for (int k = 0; k < 3; ++k) sum += m2[k] + 2 * c[k] * m1[k] + c[k] * c[k] * static_cast<double>(n_);
  return std::sqrt(std::max(0.0, sum * inv));
}

Matrix10d QuadricScatter::scatter(const Eigen::Vector3d& origin, double scale) const {
  Matrix10d S;
  for (int a = 0; a < 10; ++a) {
    for (int b = 0; b < 10; ++b) {
      const Term& ta = kRow[a];
      const Term& tb = kRow[b];
      S(a, b) = ta.coef * tb.coef * moment(ta.i + tb.i, ta.j + tb.j, ta.k + tb.k);
    }
  }
  // d(u + c) = T d(u) with c = shift - origin (see the derivation in the header).
  const Eigen::Vector3d c = shift_ - origin;
  Matrix10d T = Matrix10d::Identity();
  T(0, 6) = c.x();
  T(0, 9) = c.x() * c.x();
  T(1, 7) = c.y();
  T(1, 9) = c.y() * c.y();
  T(2, 8) = c.z();
  T(2, 9) = c.z() * c.z();
  T(3, 7) = c.z();
  T(3, 8) = c.y();
  T(3, 9) = 2 * c.y() * c.z();
  T(4, 6) = c.z();
  T(4, 8) = c.x();
  T(4, 9) = 2 * c.x() * c.z();
  T(5, 6) = c.y();
  T(5, 7) = c.x();
  T(5, 9) = 2 * c.x() * c.y();
  T(6, 9) = 2 * c.x();
  T(7, 9) = 2 * c.y();
  T(8, 9) = 2 * c.z();
  Eigen::Matrix<double, 10, 1> ds;
  const double inv = 1.0 / scale;
  ds << inv * inv, inv * inv, inv * inv, inv * inv, inv * inv, inv * inv, inv, inv, inv, 1.0;
  const Matrix10d DT = ds.asDiagonal() * T;
  return DT * S * DT.transpose();
}

}  // namespace triax
