#include "export_step.hpp"

#include <fmt/format.h>

#include "triax/io/atomic_file.hpp"
#include "triax/io/log_file.hpp"
#include "triax/io/sensor_stream.hpp"

namespace triax::cli {

void add_export_flags(CLI::App* app, ExportFlags& flags, const std::string& instance_flag) {
  app->add_option(instance_flag, flags.instance, "The autopilot's sensor slot: ArduPilot 0-2, PX4 0-3")
      ->capture_default_str();
  app->add_option("--accel-raw-unit", flags.raw_units[Sensor::accelerometer],
                  "Unit of the accelerometer readings fitted (m/s^2, g, mg; default: as the calibration records)");
  app->add_option("--gyro-raw-unit", flags.raw_units[Sensor::gyroscope],
                  "Unit of the gyroscope readings fitted (rad/s, deg/s; default: as the calibration records)");
  app->add_option("--mag-raw-unit", flags.raw_units[Sensor::magnetometer],
                  "Unit of the magnetometer readings fitted (T, uT, nT, gauss, mGauss; default: as the calibration "
                  "records)");
  app->add_option("--rostopic", flags.rostopic, "Kalibr's rostopic")->capture_default_str();
}

int run_export(const io::CalibrationFile& file, const ExportFlags& flags, const ExportRecording& recording,
               const std::string& source) {
  const auto target = io::export_target_named(flags.target);
  if (!target) return fail(Error{fmt::format("export {}: expected ardupilot, px4, kalibr or ros", flags.target)});
  io::ExportOptions options;
  options.instance = flags.instance;
  options.raw_units = flags.raw_units;
  options.rostopic = flags.rostopic;
  auto sensors = io::target_sensors(file, *target, options);
  if (!sensors) return fail(sensors.error());
  std::vector<io::DroppedError> errors;
  for (const io::TargetSensor& s : *sensors) {
    const std::string& path = recording.paths[s.sensor];
    if (path.empty()) {
      errors.push_back(io::error_over_orientations(s));
      continue;
    }
    auto load = load_options(recording.in[s.sensor], s.sensor, {s.sensor});
    if (!load) return fail(load.error());
    load->only_required = true;
    load->read_time = false;
    io::RecordingError error(s);
    ProgressLine line(path);
    load->progress = line.callback();
    auto streamed = io::stream_sensor(path, s.sensor, *load, [&](const io::SampleBlock& b) { error.add(b.x); });
    if (!streamed) return fail(streamed.error());
    errors.push_back(error.result(path));
  }
  const std::string text = io::render_export(*target, *sensors, errors, options, source);
  const bool to_stdout = flags.output.empty() || flags.output == "-";
  if (to_stdout) {
    fmt::print(out_stream(), "{}", text);
  } else if (auto s = io::write_file_atomically(flags.output, text); !s) {
    return fail(s.error());
  }
  // What is dropped, where the user sees it (standard error when the file went to standard output).
  for (std::size_t i = 0; i < sensors->size(); ++i) {
    const io::TargetSensor& s = (*sensors)[i];
    std::string line = fmt::format("{} {}: ", flags.target, to_string(s.sensor));
    for (const auto& n : s.notes) line += n + "; ";
    if (!s.static_held) {
      line += "no static calibration in the file: the target's own stays";
    } else if (s.dropped.empty()) {
      line += fmt::format("everything else held (error RMS {:.4g} {} {})", errors[i].rms, s.unit, errors[i].basis);
    } else {
      for (std::size_t k = 0; k < s.dropped.size(); ++k) line += (k ? "; " : "not held: ") + s.dropped[k];
      line += fmt::format("; error RMS {:.4g} {} {}", errors[i].rms, s.unit, errors[i].basis);
    }
    if (to_stdout) {
      fmt::print(err_stream(), "{}\n", line);
    } else {
      fmt::print(out_stream(), "{}\n", line);
    }
  }
  if (!to_stdout) fmt::print(out_stream(), "written to {}\n", flags.output);
  return kExitOk;
}

void record_log_sensor(const std::string& path, const InputFlags& in, Sensor sensor, Calibration& cal) {
  if (!io::is_log(path)) return;
  auto options = load_options(in, sensor, {sensor});
  if (!options) return;
  auto chosen = io::choose_stream(path, *options);
  if (!chosen) return;
  const std::string unit = chosen->stream.units[sensor];
  if (!unit.empty()) cal.input_unit = unit;
  if (chosen->stream.device_id) cal.device_id = chosen->stream.device_id;
  // Parameters fitted to what the firmware had calibrated would be applied to raw readings.
  if (chosen->stream.note.rfind("calibrated", 0) == 0) {
    cal.options["input_calibrated"] = fmt::format("{} stream {}: {}", path, chosen->stream.name, chosen->stream.note);
  }
}

}  // namespace triax::cli
