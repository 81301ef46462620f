// triax calibrate imu FILE -o CAL.json, or --accel ACC --gyro GYRO [--mag MAG]
#include <fmt/format.h>

#include <filesystem>

#include "calibrate_imu.hpp"
#include "triax/fit/imu_calibration.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/log_file.hpp"
#include "triax/io/recording_merge.hpp"

namespace triax::cli {

void add_imu_flags(CLI::App* app, ImuFlags& f) {
  const std::string group = "IMU (calibrate imu)";
  app->add_option("--accel", f.accel, "Accelerometer file (with timestamps), instead of FILE")->group(group);
  app->add_option("--gyro", f.gyro, "Gyroscope file (with timestamps), aligned to the accelerometer's by time")
      ->group(group);
  app->add_option("--mag", f.mag, "Magnetometer file (with timestamps), optional")->group(group);
  app->add_option("--init-static", f.init_static,
                  "Seconds of the initial still period (default: detected from the start of the recording)")
      ->group(group);
  app->add_option("--accel-loss", f.accel_loss, "Robust loss of the accelerometer pose fit: none, huber, cauchy")
      ->capture_default_str()
      ->group(group);
  app->add_option("--min-poses", f.min_poses, "Fewest still poses accepted")->capture_default_str()->group(group);
  app->add_option("--thresholds", f.thresholds,
                  "Multiples of the noise variance swept for the still threshold (default 2,3,4,5,6,8,10,12,16,20)")
      ->delimiter(',')
      ->group(group);
}

namespace {

void print_sensor(const Calibration& c, const std::string& what, const std::string& residual) {
  fmt::print(out_stream(), "{}:\n  A =\n{}", what, matrix_text(c.A, 4));
  if (c.A_std) fmt::print(out_stream(), "  A standard error =\n{}", matrix_text(*c.A_std, 4));
  fmt::print(out_stream(), "  b = {}\n", vector_text(c.b));
  if (c.b_std) fmt::print(out_stream(), "  b standard error = {}\n", vector_text(*c.b_std));
  fmt::print(out_stream(), "  {}\n", residual);
}

}  // namespace

Expected<ImuRecording> load_imu_recording(const std::string& input, const InputFlags& in, const ImuFlags& imu) {
  const bool separate = !imu.accel.empty() || !imu.gyro.empty();
  if (separate && !input.empty()) return Error{"give FILE or --accel/--gyro files, not both"};
  if (!separate && input.empty()) {
    return Error{"an IMU calibration needs FILE, or --accel ACC --gyro GYRO [--mag MAG]"};
  }
  if (separate && (imu.accel.empty() || imu.gyro.empty())) {
    return Error{"separate files need both --accel and --gyro"};
  }
  auto one = [&](const std::string& path, Sensor s) -> Expected<io::Recording> {
    auto o = load_options(in, s, {s});
    if (!o) return o.error();
    o->only_required = true;
    auto rec = load(path, *o);
    if (!rec) return rec;
    if (rec->t_ns.empty()) return Error{fmt::format("{}: aligning separate files needs a time column", path)};
    return rec;
  };
  ImuRecording out;
  if (separate) {
    auto acc = one(imu.accel, Sensor::accelerometer);
    if (!acc) return acc.error();
    auto gyr = one(imu.gyro, Sensor::gyroscope);
    if (!gyr) return gyr.error();
    auto merged = io::merge_imu(*acc, *gyr);
    if (!merged) return merged.error();
    out.imu = std::move(*merged);
  } else {
    auto o = load_options(in, std::nullopt, {Sensor::accelerometer, Sensor::gyroscope});
    if (!o) return o.error();
    if (!imu.mag.empty()) o->only_required = true;  // the magnetometer comes from --mag
    auto rec = load(input, *o);
    if (!rec) return rec.error();
    out.imu = std::move(*rec);
    if (imu.mag.empty() && io::is_log(input) && !out.imu.has(Sensor::magnetometer)) {
      // A log's magnetometer is a stream of its own: the one beside the IMU's.
      auto chosen = io::choose_stream(input, *o);
      const io::LogStream* mag = chosen ? io::magnetometer_beside(chosen->contents, chosen->stream) : nullptr;
      if (mag) {
        InputFlags mag_in = in;
        mag_in.stream = mag->name;
        mag_in.instance = -1;
        auto m = load_options(mag_in, Sensor::magnetometer, {Sensor::magnetometer});
        if (!m) return m.error();
        m->only_required = true;
        auto mag_rec = load(input, *m);
        if (!mag_rec) return mag_rec.error();
        out.magnetometer = std::move(*mag_rec);
        out.magnetometer_stream = mag->name;
      }
    }
  }
  if (!imu.mag.empty()) {
    auto mag = one(imu.mag, Sensor::magnetometer);
    if (!mag) return mag.error();
    out.magnetometer = std::move(*mag);
  }
  return out;
}

Expected<ImuOptions> imu_options(const ImuFlags& imu, double gravity, const StaticOptions& still, const MagFlags& mag,
                                 const FitOptions& mag_fit) {
  ImuOptions o;
  o.gravity = gravity;
  o.accel_unit = accel_unit(gravity);
  if (!(imu.init_static >= 0)) return Error{"--init-static: expected seconds >= 0"};
  o.init_static_s = imu.init_static;
  if (!imu.thresholds.empty()) {
    for (double t : imu.thresholds) {
      if (!(t > 0) || !std::isfinite(t)) return Error{fmt::format("--thresholds {}: expected values > 0", t)};
    }
    o.threshold_factors = imu.thresholds;
  }
  o.still = still;
  o.turn_angle_deg = imu.turn_angle;
  o.turn_angle_std_deg = imu.turn_angle_std;
  if (imu.min_poses < 10) return Error{"--min-poses: expected at least 10 (the accelerometer has 9 parameters)"};
  o.min_poses = imu.min_poses;
  const auto loss = robust_loss_from_string(imu.accel_loss);
  if (!loss) return Error{fmt::format("--accel-loss {}: expected none, huber or cauchy", imu.accel_loss)};
  o.accel_loss = *loss;
  auto m = mag_options(mag, mag_fit);
  if (!m) return m.error();
  o.magnetometer = *m;
  return o;
}

io::ImuSummary imu_summary(const io::Recording& rec, const ImuCalibration& cal) {
  io::ImuSummary summary;
  summary.initial_start_s = rec.time_s(cal.initial.first);
  summary.initial_end_s = rec.time_s(cal.initial.second - 1);
  summary.initial_source = cal.initial_source;
  summary.threshold_factor = cal.threshold_factor;
  for (const auto& t : cal.sweep) summary.sweep.push_back({t.factor, t.poses, t.residual});
  for (const auto& p : cal.poses) summary.poses_s.emplace_back(rec.time_s(p.begin), rec.time_s(p.end - 1));
  if (cal.alignment) {
    summary.dip_deg = cal.alignment->dip_deg;
    summary.dip_std_deg = cal.alignment->dip_std_deg;
    summary.mag_rotation_std_deg = cal.alignment->rotation_std_deg;
  }
  summary.warnings = cal.warnings;
  return summary;
}

// CAL.json's sections of an IMU calibration of `loaded` (merged into `file`), with the inputs
// and units recorded, and the recording the export reads them from.
ImuFile imu_calibration_file(const ImuRequest& r, const ImuRecording& loaded, ImuCalibration& cal,
                             io::CalibrationFile file) {
  const io::Recording& rec = loaded.imu;
  const std::string source = r.input.empty() ? r.imu.accel + " + " + r.imu.gyro : r.input;
  cal.accelerometer.options["input"] = source;
  cal.gyroscope.options["input"] = source;
  cal.accelerometer.temperature = cal.gyroscope.temperature = mean_temperature(rec);
  file[Sensor::accelerometer] = cal.accelerometer;
  file[Sensor::gyroscope] = cal.gyroscope;
  if (cal.magnetometer) {
    cal.magnetometer->options["input"] = r.imu.mag.empty() ? r.input : r.imu.mag;
    if (!loaded.magnetometer_stream.empty()) cal.magnetometer->options["stream"] = loaded.magnetometer_stream;
    if (!r.field_source.empty()) cal.magnetometer->options["field_source"] = r.field_source;
    file[Sensor::magnetometer] = *cal.magnetometer;
  }
  // The units and device ids the log states, or as given.
  ExportRecording recording;
  recording.in.fill(r.in);
  if (!loaded.magnetometer_stream.empty()) {
    recording.in[Sensor::magnetometer].stream = loaded.magnetometer_stream;
    recording.in[Sensor::magnetometer].instance = -1;
  }
  for (Sensor s : kAllSensors) {
    auto& c = file[s];
    if (!c || (s == Sensor::magnetometer && !cal.magnetometer)) continue;
    const std::string path = s == Sensor::magnetometer    ? (r.imu.mag.empty() ? r.input : r.imu.mag)
                             : !r.input.empty()           ? r.input
                             : s == Sensor::accelerometer ? r.imu.accel
                                                          : r.imu.gyro;
    recording.paths[s] = path;
    c->input_unit = r.exported.raw_units[s];
    if (c->input_unit.empty()) record_log_sensor(path, recording.in[s], s, *c);
  }
  io::ImuSummary summary = imu_summary(rec, cal);
  file.imu = summary;
  return {std::move(file), std::move(recording), source};
}

void print_imu_calibration(const ImuCalibration& cal, const io::Recording& rec, const std::string& source) {
  const io::ImuSummary summary = imu_summary(rec, cal);
  fmt::print(out_stream(), "IMU of {}: {} samples, {:.1f} s\n", source, rec.size(), rec.time_s(rec.size() - 1));
  fmt::print(out_stream(), "  initial still period {:.1f}-{:.1f} s ({})\n", summary.initial_start_s,
             summary.initial_end_s, initial_source_words(summary.initial_source));
  fmt::print(out_stream(), "  still threshold {} x the noise variance (sweep: ", cal.threshold_factor);
  for (std::size_t k = 0; k < cal.sweep.size(); ++k) {
    const auto& t = cal.sweep[k];
    fmt::print(out_stream(), "{}{}: {} poses{}", k ? ", " : "", t.factor, t.poses,
               t.residual > 0 ? fmt::format(" rms {:.2e}", t.residual) : "");
  }
  fmt::print(out_stream(), ")\n  {} still poses used\n", cal.poses.size());
  print_sensor(cal.accelerometer, "accelerometer",
               fmt::format("RMS of 1 - |a|/g over the poses: before {:.5f}, after {:.6f}",
                           cal.accelerometer.stats.norm_rms_before, cal.accelerometer.stats.norm_rms_after));
  print_sensor(
      cal.gyroscope, "gyroscope (rad/s, in the accelerometer's frame)",
      fmt::format("RMS gravity-direction misfit over {} turns: {:.3g} rad{}", cal.gyroscope.intervals,
                  cal.gyroscope.stats.turn_misfit ? cal.gyroscope.stats.turn_misfit->after_rad : 0.0,
                  cal.gyroscope.options.count("known_turns")
                      ? fmt::format("; and {} revolutions of a known angle", cal.gyroscope.options.at("known_turns"))
                      : ""));
  if (cal.magnetometer) {
    print_sensor(
        *cal.magnetometer, "magnetometer (rotated into the accelerometer's frame)",
        fmt::format("RMS of 1 - |h|/H: after {:.5f}; dip {:.3f} +- {:.3f} deg", cal.magnetometer->stats.norm_rms_after,
                    cal.alignment->dip_deg, cal.alignment->dip_std_deg));
  }
}

int calibrate_imu_command(const ImuRequest& r) {
  if (r.update && r.output.empty()) return fail(Error{"--update needs -o FILE"});
  const auto o = imu_options(r.imu, r.gravity, r.still, r.mag, r.mag_fit);
  if (!o) return fail(o.error());
  auto loaded = load_imu_recording(r.input, r.in, r.imu);
  if (!loaded) return fail(loaded.error());
  const io::Recording& rec = loaded->imu;
  auto cal = calibrate_imu(rec, *o, loaded->magnetometer ? &*loaded->magnetometer : nullptr);
  if (!cal && !loaded->magnetometer_stream.empty() && cal.error().message.rfind("magnetometer: ", 0) == 0) {
    // The log's magnetometer was taken unasked: the IMU is calibrated without it, and the user told why.
    warn(fmt::format("{}: the magnetometer stream {} left out: {}", r.input, loaded->magnetometer_stream,
                     cli_words(cal.error())));
    loaded->magnetometer.reset();
    loaded->magnetometer_stream.clear();
    cal = calibrate_imu(rec, *o, nullptr);
  }
  if (!cal) return fail(cal.error());

  io::CalibrationFile file;
  if (r.update && std::filesystem::exists(r.output)) {
    auto existing = io::read_calibration(r.output);
    if (!existing) return fail(existing.error());
    file = std::move(*existing);
  }
  auto built = imu_calibration_file(r, *loaded, *cal, std::move(file));
  file = std::move(built.file);
  ExportRecording& recording = built.recording;
  const std::string& source = built.source;

  if (r.output.empty() && !r.exported.target.empty()) {
    for (const auto& w : cal->warnings) warn(w);
    return run_export(file, r.exported, recording, source);
  }
  if (r.output.empty()) {
    fmt::print(out_stream(), "{}", io::to_json(file));
  } else {
    if (auto s = io::write_calibration(r.output, file); !s) return fail(s.error());
    print_imu_calibration(*cal, rec, source);
    fmt::print(out_stream(), "  written to {}\n", r.output);
  }
  for (const auto& w : cal->warnings) warn(w);
  if (cal->magnetometer) {
    for (const auto& w : cal->magnetometer->warnings) warn("magnetometer: " + w);
  }
  if (!r.exported.target.empty()) return run_export(file, r.exported, recording, r.output.empty() ? source : r.output);
  return kExitOk;
}

}  // namespace triax::cli
