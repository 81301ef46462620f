// The checks several fits' Options share, worded alike: each returns the fact that is
// wrong, in the library's own words (the CLI and Python say which of their flags set it).
// Internal header.
#pragma once

#include <fmt/format.h>

#include <cmath>

#include "triax/core/expected.hpp"

namespace triax::detail {

inline Status check_iterations(int max_iterations) {
  if (max_iterations < 1) return Error{fmt::format("{} iterations at most: expected >= 1", max_iterations)};
  return Ok{};
}

// `zero_means`: what a scale of 0 asks for ("from the noise").
inline Status check_loss_scale(double loss_scale, const char* zero_means) {
  if (!(loss_scale >= 0) || !std::isfinite(loss_scale)) {
    return Error{fmt::format("loss scale {}: expected a finite number >= 0 (0: {})", loss_scale, zero_means)};
  }
  return Ok{};
}

inline Status check_gravity(double gravity) {
  if (!(gravity > 0) || !std::isfinite(gravity)) {
    return Error{fmt::format("gravity {}: expected a finite number > 0", gravity)};
  }
  return Ok{};
}

}  // namespace triax::detail
