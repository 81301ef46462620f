// The names the magnetometer's calibration is described by, below every layer that uses them:
// the model of its soft iron and the robust loss of its fit.
#pragma once

#include <optional>
#include <string_view>

namespace triax {

// hard: A a scale times the identity; diagonal: a scale per axis; full: A upper-triangular
// (the three the maximum-likelihood refinement chooses among); planar: turns about one axis
// only, the horizontal field (fit/mag_planar).
enum class MagModel { hard, diagonal, full, planar };
std::string_view to_string(MagModel model);
std::optional<MagModel> mag_model_from_string(std::string_view name);

enum class RobustLoss { none, huber, cauchy };
std::string_view to_string(RobustLoss loss);
std::optional<RobustLoss> robust_loss_from_string(std::string_view name);

}  // namespace triax
