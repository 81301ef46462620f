// The magnetometer's flags, shared by `calibrate mag` and `calibrate imu`.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/fit/mag_calibrator.hpp"

namespace triax::cli {

struct MagFlags {
  std::string model = "auto";
  std::string loss = "huber";
  double loss_scale = 0.0;
  std::size_t per_cell = MagCalibratorOptions{}.per_cell;
  double coverage_warning = MagCalibratorOptions{}.coverage_warning;
  bool no_bounds = false;
  bool strict_bounds = false;
  std::vector<double> field_range;
  double max_offset = MagBounds{}.max_offset_ratio;
  double max_axis_ratio = MagBounds{}.max_axis_ratio;
  bool progress = false;
};

void add_mag_flags(CLI::App* app, MagFlags& m);
Expected<MagCalibratorOptions> mag_options(const MagFlags& m, const FitOptions& fit);

// The WMM field strength in `unit` for LAT LON ALT DATE, and a line saying where it came from.
Expected<std::pair<double, std::string>> field_from_wmm(const std::vector<std::string>& args, const std::string& unit);

}  // namespace triax::cli
