#include "triax/core/mag_model.hpp"

namespace triax {

std::string_view to_string(MagModel model) {
  switch (model) {
    case MagModel::hard:
      return "hard";
    case MagModel::diagonal:
      return "diagonal";
    case MagModel::full:
      return "full";
    case MagModel::planar:
      return "planar";
  }
  return "?";
}

std::optional<MagModel> mag_model_from_string(std::string_view name) {
  for (MagModel m : {MagModel::hard, MagModel::diagonal, MagModel::full, MagModel::planar}) {
    if (name == to_string(m)) return m;
  }
  return std::nullopt;
}

std::string_view to_string(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::none:
      return "none";
    case RobustLoss::huber:
      return "huber";
    case RobustLoss::cauchy:
      return "cauchy";
  }
  return "?";
}

std::optional<RobustLoss> robust_loss_from_string(std::string_view name) {
  for (RobustLoss l : {RobustLoss::none, RobustLoss::huber, RobustLoss::cauchy}) {
    if (name == to_string(l)) return l;
  }
  return std::nullopt;
}

}  // namespace triax
