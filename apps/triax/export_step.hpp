// What `triax export` and `calibrate --export` share: a calibration written in a target's
// terms, with what the target drops and the error that leaves, measured on the recording
// where there is one.
#pragma once

#include <array>
#include <string>

#include "cli_common.hpp"
#include "triax/io/parameter_export.hpp"

namespace triax::cli {

struct ExportFlags {
  std::string target;  // ardupilot, px4, kalibr, ros
  std::string output;  // the file; "-" or empty: standard output
  int instance = 0;
  PerSensor<std::string> raw_units;  // --accel-raw-unit, ...
  std::string rostopic = "/imu0";
};
// The slot (named `instance_flag`), --accel-raw-unit, --gyro-raw-unit, --mag-raw-unit, --rostopic.
void add_export_flags(CLI::App* app, ExportFlags& flags, const std::string& instance_flag);

// The recording the error of what is dropped is measured on, per sensor (empty: over all
// orientations instead).
struct ExportRecording {
  PerSensor<std::string> paths;
  PerSensor<InputFlags> in;  // how each is read (a log's stream)
};

// Writes the target's file and prints, per sensor, what it drops and the error.
int run_export(const io::CalibrationFile& file, const ExportFlags& flags, const ExportRecording& recording,
               const std::string& source);

// The unit and device id a log states for `sensor`'s stream, into `cal` (nothing for text).
void record_log_sensor(const std::string& path, const InputFlags& in, Sensor sensor, Calibration& cal);

}  // namespace triax::cli
