// The magnetometer's flags, shared by `calibrate mag`, `calibrate imu` and `live`, and what
// `calibrate mag` and `live` make of the calibrator's result.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/fit/calibrate.hpp"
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

// MagCalibrator::finish's result as calibrate mag reports it: an error named by `input`, the
// field marked estimated where none was given, refused when not finite, with the method's reason.
Expected<CalibrationRun> mag_calibration_run(Expected<Calibration> finished, const std::string& input,
                                             const FitOptions& fit);

// The field the magnetometer is fitted to, from --field, --field-unit and --field-from-wmm.
struct FieldChoice {
  double strength = 0.0;  // 0: estimated by the fit
  std::string unit;       // of the calibrated output: --field-unit, "units of --field" or "input units"
  std::string source;     // the WMM's line, when it gave the strength
};
Expected<FieldChoice> choose_field(double field, const std::string& field_unit, const std::vector<std::string>& wmm);

// The WMM field strength in `unit` for LAT LON ALT DATE, and a line saying where it came from.
Expected<std::pair<double, std::string>> field_from_wmm(const std::vector<std::string>& args, const std::string& unit);

}  // namespace triax::cli
