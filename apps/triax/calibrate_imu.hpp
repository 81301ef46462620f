// triax calibrate imu: the flags of its own and the run, called by `calibrate`.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "export_step.hpp"
#include "mag_flags.hpp"
#include "triax/fit/imu_calibration.hpp"
#include "triax/fit/method.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/static/static_detector.hpp"

namespace triax::cli {

struct ImuFlags {
  std::string accel, gyro, mag;  // separate files, aligned by time
  double init_static = 0.0;
  std::string accel_loss = "none";
  std::size_t min_poses = 12;
  std::vector<double> thresholds;
  std::optional<double> turn_angle;  // --turn-angle: revolutions of a known angle inside the poses
  double turn_angle_std = 1.0;
};
void add_imu_flags(CLI::App* app, ImuFlags& f);

struct ImuRequest {
  std::string input;  // one file with all sensors, or empty with ImuFlags' files
  InputFlags in;
  StaticOptions still;
  double gravity = 1.0;
  FitOptions mag_fit;  // field, unit
  MagFlags mag;
  ImuFlags imu;
  std::string output;
  bool update = false;
  std::string field_source;
  ExportFlags exported;  // --export, when asked
};
int calibrate_imu_command(const ImuRequest& request);

// The IMU recording: FILE, or the --accel/--gyro files merged by time; a --mag file stays
// apart, at its own rate.
struct ImuRecording {
  io::Recording imu;
  std::optional<io::Recording> magnetometer;
  std::string magnetometer_stream;  // a log's magnetometer stream taken beside the IMU's
};
Expected<ImuRecording> load_imu_recording(const std::string& input, const InputFlags& in, const ImuFlags& imu);
// calibrate_imu's options from the flags.
Expected<ImuOptions> imu_options(const ImuFlags& imu, double gravity, const StaticOptions& still, const MagFlags& mag,
                                 const FitOptions& mag_fit);

// CAL.json's sections of an IMU calibration (merged into `file`, as --update does), the
// recording the export reads the units and ids from, and the input's name as printed.
struct ImuFile {
  io::CalibrationFile file;
  ExportRecording recording;
  std::string source;
};
ImuFile imu_calibration_file(const ImuRequest& r, const ImuRecording& loaded, ImuCalibration& cal,
                             io::CalibrationFile file);
// What calibrate imu prints of it.
void print_imu_calibration(const ImuCalibration& cal, const io::Recording& rec, const std::string& source);

// What CAL.json's "imu" section records of a calibration.
io::ImuSummary imu_summary(const io::Recording& rec, const ImuCalibration& cal);

}  // namespace triax::cli
