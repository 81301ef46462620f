#include "second_difference_sum.hpp"

namespace triax {
namespace {

// Eight doubles, loaded from any address (the phase blocks are not 64-byte aligned).
using Lanes = double __attribute__((vector_size(64), aligned(8), may_alias));

// By reference: a vector this wide passed by value changes the calling convention per target.
inline void add_terms(Lanes& sum, const double* s0, const double* s1, const double* s2, std::size_t i) {
  const Lanes t = *reinterpret_cast<const Lanes*>(s2 + i) - 2.0 * *reinterpret_cast<const Lanes*>(s1 + i) +
                  *reinterpret_cast<const Lanes*>(s0 + i);
  sum += t * t;
}

}  // namespace

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
double
second_difference_sum(const double* s0, const double* s1, const double* s2, std::size_t n) {
  // Four independent accumulators hide the add's latency.
  Lanes a0{}, a1{}, a2{}, a3{};
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    add_terms(a0, s0, s1, s2, i);
    add_terms(a1, s0, s1, s2, i + 8);
    add_terms(a2, s0, s1, s2, i + 16);
    add_terms(a3, s0, s1, s2, i + 24);
  }
  const Lanes a = (a0 + a1) + (a2 + a3);
  double sum = 0.0;
  for (int k = 0; k < 8; ++k) sum += a[k];
  for (; i < n; ++i) {
    const double t = s2[i] - 2.0 * s1[i] + s0[i];
    sum += t * t;
  }
  return sum;
}

}  // namespace triax
