// triax calibrate thermal FILE -o CAL.json [--sensor accel,gyro,mag] [--order auto|1|2|3]
#include <fmt/format.h>

#include <filesystem>

#include "calibrate_thermal.hpp"
#include "export_step.hpp"
#include "triax/fit/thermal_fit.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/log_file.hpp"
#include "triax/io/recording_merge.hpp"

namespace triax::cli {

void add_thermal_flags(CLI::App* app, ThermalFlags& f) {
  const std::string group = "Thermal (calibrate thermal)";
  app->add_option("--sensor", f.sensors, "Sensors to fit, as accel,gyro,mag (default: each the file has)")
      ->group(group);
  app->add_option("--order", f.order, "Polynomial order: auto (the lowest no higher order beats), 1, 2 or 3")
      ->capture_default_str()
      ->group(group);
  app->add_option("--reference-temperature", f.reference_temperature,
                  "T_ref, deg C (default: the middle of the range recorded)")
      ->group(group);
  app->add_option("--temperature-stream", f.temperature_stream,
                  "A log's temperature stream (ROS: a sensor_msgs/Temperature topic), interpolated to the samples' "
                  "stamps; by default the log's only one, where the sensor's stream has none")
      ->group(group);
}

namespace {

Expected<std::vector<Sensor>> thermal_sensors(const std::string& list, const io::Recording& rec) {
  std::vector<Sensor> sensors;
  if (list.empty()) {
    for (Sensor s : kAllSensors) {
      if (rec.has(s)) sensors.push_back(s);
    }
    return sensors;
  }
  const std::string items = list + ",";
  for (std::size_t pos = 0, comma; (comma = items.find(',', pos)) != std::string::npos; pos = comma + 1) {
    const std::string name = items.substr(pos, comma - pos);
    if (name.empty()) continue;
    const auto s = sensor_from_string(name);
    if (!s) return Error{fmt::format("--sensor: \"{}\" is not accel, gyro or mag", name)};
    if (!rec.has(*s))
      return Error{fmt::format("{}: --sensor {}: the recording has no {}", rec.path, name, to_string(*s))};
    if (std::find(sensors.begin(), sensors.end(), *s) == sensors.end()) sensors.push_back(*s);
  }
  return sensors;
}

// A log's stream without temperatures: the ones that have them, to choose from.
Error no_temperature_in_log(const std::string& path, const io::LoadOptions& options) {
  std::string with;
  if (auto contents = io::inspect_log(path)) {
    for (const auto& stream : contents->streams) {
      if (!stream.temperature) continue;
      std::string sensors;
      for (Sensor s : stream.sensors) sensors += fmt::format("{}{}", sensors.empty() ? "" : " + ", to_string(s));
      with += fmt::format("{}{} ({})", with.empty() ? "" : ", ", stream.name, sensors);
    }
  }
  auto chosen = io::choose_stream(path, options);
  const std::string name = chosen ? chosen->stream.name : options.stream;
  if (with.empty()) return Error{fmt::format("{}: no stream of this log has a temperature", path)};
  return Error{
      fmt::format("{}: the stream {} has no temperature; these have one: {}: give --stream NAME (one "
                  "sensor's stream at a time, with --update to gather them in one CAL.json)",
                  path, name, with)};
}

// The log's temperature stream beside the sensor's: the one asked for, else the only stream
// of temperatures alone.
Expected<std::pair<io::Recording, std::string>> temperature_beside(const std::string& path,
                                                                   const io::LoadOptions& options,
                                                                   const std::string& asked) {
  std::string name = asked;
  if (name.empty()) {
    auto contents = io::inspect_log(path);
    if (!contents) return contents.error();
    std::vector<std::string> alone;
    for (const auto& stream : contents->streams) {
      if (stream.temperature && stream.sensors.empty()) alone.push_back(stream.name);
    }
    if (alone.size() != 1) return no_temperature_in_log(path, options);
    name = alone.front();
  }
  io::LoadOptions o = options;
  o.stream = name;
  o.instance = -1;
  auto rec = io::load_recording(path, o);
  if (!rec) return rec.error();
  if (rec->temperature.size() < 2 || rec->t_ns.size() != rec->temperature.size()) {
    return Error{fmt::format("{}: the stream {} has no temperatures with stamps", path, name)};
  }
  return std::pair(std::move(*rec), name);
}

void print_thermal(const ThermalCalibration& t) {
  static const char* powers[] = {"", " u", " u^2", " u^3"};
  std::string terms = "c0";
  for (int k = 1; k <= t.order; ++k) terms += fmt::format(" + c{}{}", k, powers[k]);
  fmt::print(out_stream(), "{}: order {} ({})\n", to_string(t.sensor), t.order, t.order_reason);
  fmt::print(out_stream(), "  bias(T) = {}, u = T - {:.2f} deg C, T clamped to {:.2f}..{:.2f}{}\n", terms, t.T_ref,
             t.T_min, t.T_max, t.unit.empty() ? "" : fmt::format("; in {} per deg C^k", t.unit));
  for (int a = 0; a < 3; ++a) {
    const auto& c = t.coefficients[static_cast<std::size_t>(a)];
    const auto& s = t.coefficients_std[static_cast<std::size_t>(a)];
    std::string line;
    for (std::size_t k = 0; k < c.size(); ++k) line += fmt::format("  c{} {:11.4e} +- {:.2e}", k, c[k], s[k]);
    fmt::print(out_stream(), "  {}:{}\n", "xyz"[a], line);
  }
  Eigen::Vector3d lo = t.bias_change(t.T_min), hi = lo, worst_std = Eigen::Vector3d::Zero();
  for (int g = 0; g <= 100; ++g) {
    const double T = t.T_min + (t.T_max - t.T_min) * g / 100.0;
    lo = lo.cwiseMin(t.bias_change(T));
    hi = hi.cwiseMax(t.bias_change(T));
    worst_std = worst_std.cwiseMax(t.bias_change_std(T));
  }
  fmt::print(out_stream(),
             "  bias change over the range: x {:.3g} to {:.3g}, y {:.3g} to {:.3g}, z {:.3g} to {:.3g} (error at most "
             "{})\n",
             lo[0], hi[0], lo[1], hi[1], lo[2], hi[2], vector_text(worst_std));
  fmt::print(out_stream(), "  residual RMS of the bin means {}; errors x{:.3g} the white-noise figure\n",
             vector_text(t.residual_rms), t.noise_inflation);
  if (t.hysteresis) {
    fmt::print(out_stream(), "  warm-up against cool-down: up to {} (+- {})\n", vector_text(*t.hysteresis),
               vector_text(*t.hysteresis_std));
  }
  for (const auto& w : t.warnings) warn(w);
}

}  // namespace

int calibrate_thermal_command(const ThermalRequest& r) {
  if (r.input.empty()) return fail(Error{"calibrate thermal: FILE is required"});
  ThermalOptions options;
  options.still = r.still;
  if (r.thermal.order != "auto") {
    if (r.thermal.order.size() != 1 || r.thermal.order[0] < '1' || r.thermal.order[0] > '3') {
      return fail(Error{fmt::format("--order {}: expected auto, 1, 2 or 3", r.thermal.order)});
    }
    options.order = r.thermal.order[0] - '0';
  }
  options.reference_temperature = r.thermal.reference_temperature;
  if (auto s = options.validate(); !s) return fail(s.error());
  auto load_opts = load_options(r.in, std::nullopt, {});
  if (!load_opts) return fail(load_opts.error());
  auto rec = load(r.input, *load_opts);
  if (!rec) return fail(rec.error());
  if (io::is_log(r.input) && (rec->temperature.empty() || !r.thermal.temperature_stream.empty())) {
    auto beside = temperature_beside(r.input, *load_opts, r.thermal.temperature_stream);
    if (!beside) return fail(beside.error());
    auto merged = io::merge_by_time(*rec, {std::move(beside->first)});
    if (!merged) return fail(merged.error());
    warn(fmt::format("{}: temperatures from the stream {}, interpolated to the samples' stamps", r.input,
                     beside->second));
    rec = std::move(merged);
  }
  auto sensors = thermal_sensors(r.thermal.sensors, *rec);
  if (!sensors) return fail(sensors.error());
  if (sensors->empty())
    return fail(Error{fmt::format("{}: found no accelerometer, gyroscope or magnetometer", r.input)});
  auto fit = fit_thermal(*rec, *sensors, options);
  if (!fit) return fail(fit.error());

  io::CalibrationFile file;
  if (r.update && std::filesystem::exists(r.output)) {
    auto existing = io::read_calibration(r.output);
    if (!existing) return fail(existing.error());
    file = std::move(*existing);
  }
  for (ThermalCalibration& t : fit->sensors) {
    Calibration stated;  // what a log says of the stream: its unit and device id
    record_log_sensor(r.input, r.in, t.sensor, stated);
    const std::string& given = r.exported.raw_units[t.sensor];
    t.unit = given.empty() ? stated.input_unit : given;
    t.device_id = stated.device_id;
    file.thermal[t.sensor] = t;
  }
  if (r.output.empty()) {
    for (const auto& t : fit->sensors) {
      for (const auto& w : t.warnings) warn(w);
    }
    if (!r.exported.target.empty()) return run_export(file, r.exported, {}, r.input);
    fmt::print(out_stream(), "{}", io::to_json(file));
    return kExitOk;
  }
  if (auto s = io::write_calibration(r.output, file); !s) return fail(s.error());
  const double share = 100.0 * static_cast<double>(fit->moving_samples) / static_cast<double>(rec->size());
  fmt::print(out_stream(),
             "thermal calibration of {}: {} still samples in {} interval{} ({:.1f} % left out as moving), {:.2f} to "
             "{:.2f} deg C\n",
             r.input, fit->still_samples, fit->intervals, fit->intervals == 1 ? "" : "s", share, fit->T_min,
             fit->T_max);
  for (const auto& t : fit->sensors) print_thermal(t);
  fmt::print(out_stream(), "  written to {}\n", r.output);
  if (!r.exported.target.empty()) return run_export(file, r.exported, {}, r.output);
  return kExitOk;
}

}  // namespace triax::cli
