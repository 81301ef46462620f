// Whether this processor runs AVX2: the few kernels written for it (power sums, normal
// equations, arccosines) are chosen at run time, the build staying x86-64's baseline.
// Internal header.
#pragma once

namespace triax::detail {

inline bool has_avx2() {
#if defined(__x86_64__) || defined(__i386__)
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
#else
  return false;
#endif
}

}  // namespace triax::detail
