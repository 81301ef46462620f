// splitmix64's output function (Steele, Lea and Flood 2014): a 64-bit value mixed so that
// neighbouring inputs give unrelated outputs. It seeds the simulator's generator and ranks the
// magnetometer's samples for their uniform thinning; the same on every platform.
#pragma once

#include <cstdint>

namespace triax {

inline constexpr std::uint64_t kSplitmixIncrement = 0x9E3779B97F4A7C15ull;

// The mix of x + the golden-ratio increment: one step of the splitmix64 sequence from x.
constexpr std::uint64_t splitmix64(std::uint64_t x) {
  std::uint64_t z = x + kSplitmixIncrement;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace triax
