// triax calibrate thermal: the flags of its own and the run, called by `calibrate`.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "cli_common.hpp"
#include "export_step.hpp"
#include "triax/static/static_detector.hpp"

namespace triax::cli {

struct ThermalFlags {
  std::string sensors;  // accel,gyro,mag; empty: each the file has
  std::string order = "auto";
  std::optional<double> reference_temperature;
  std::string temperature_stream;  // a log's temperature stream beside the sensor's (ROS)
};
void add_thermal_flags(CLI::App* app, ThermalFlags& f);

struct ThermalRequest {
  std::string input;
  InputFlags in;
  StaticOptions still;
  ThermalFlags thermal;
  std::string output;
  bool update = false;
  ExportFlags exported;  // --export, when asked
};
int calibrate_thermal_command(const ThermalRequest& request);

}  // namespace triax::cli
