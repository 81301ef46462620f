// `triax compare`: every method of the paper and triax's own, with and without mean removal, on
// one recording, each with the paper's figures. A use of the fits, as the command is, so it
// sits above them (quality/ only measures).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/io/recording.hpp"
#include "triax/quality/evaluate.hpp"

namespace triax {

struct MethodOutcome {
  std::string method;  // "none" for the raw readings
  bool centered = true;
  std::optional<Calibration> calibration;
  Error failure;  // why there is no calibration (no message where there is one)
  Figures figures;
};

struct Comparison {
  Sensor sensor;
  bool six_position = false;
  double reference = 0.0;
  bool reference_estimated = false;
  std::size_t samples = 0;
  std::vector<MethodOutcome> outcomes;
};

Expected<Comparison> compare_methods(const io::Recording& rec, Sensor sensor, const CalibrateOptions& options);

}  // namespace triax
