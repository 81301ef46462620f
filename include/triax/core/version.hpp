#pragma once

namespace triax {
inline constexpr const char* kVersion = "0.1.0";
// The convention every calibration file states, spelled once.
inline constexpr const char* kConvention = "x_hat = A (x_m - b)";
}  // namespace triax
