// The k-th smallest of values >= 0, without sorting or copying them.
#pragma once

#include <algorithm>
#include <bit>
#include <cstdint>
#include <span>
#include <vector>

namespace triax::detail {

// The value nth_element would put at position k < v.size() of `v`, for values >= 0 (or
// NaN), whose bit patterns sort as the values do; `v` left as it is. The bits between the
// smallest and the largest value counted in bins (a quarter as many as the values, 256 to
// 2^16 of them: a few values each, and the counts in the cache), then the k-th among the
// few in its bin: three passes, no copy of `v`.
inline double kth_smallest_nonnegative(std::span<const double> v, std::size_t k) {
  const auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  std::uint64_t lo = UINT64_MAX, hi = 0;
  for (double x : v) lo = std::min(lo, bits(x)), hi = std::max(hi, bits(x));
  const std::size_t bins = std::clamp<std::size_t>(std::bit_ceil(v.size() / 4), 256, std::size_t{1} << 16);
  int shift = 0;
  while (((hi - lo) >> shift) >= bins) ++shift;
  std::vector<std::uint32_t> count(bins);
  for (double x : v) ++count[(bits(x) - lo) >> shift];
  std::size_t bin = 0;
  while (k >= count[bin]) k -= count[bin++];
  std::vector<std::uint64_t> in_bin;
  in_bin.reserve(count[bin]);
  for (double x : v) {
    if (((bits(x) - lo) >> shift) == bin) in_bin.push_back(bits(x));
  }
  std::nth_element(in_bin.begin(), in_bin.begin() + static_cast<std::ptrdiff_t>(k), in_bin.end());
  return std::bit_cast<double>(in_bin[k]);
}

}  // namespace triax::detail
