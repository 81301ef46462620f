// triax calibrate accel|gyro|mag FILE -o CAL.json
#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>

#include "calibrate_imu.hpp"
#include "calibrate_thermal.hpp"
#include "calibration_summary.hpp"
#include "cli_common.hpp"
#include "export_step.hpp"
#include "field_angle_check.hpp"
#include "flag_scope.hpp"
#include "mag_flags.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/fit/gyro_known_turns.hpp"
#include "triax/geo/wmm.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/log_file.hpp"
#include "triax/io/npy.hpp"
#include "triax/io/sections.hpp"
#include "triax/io/sensor_stream.hpp"
#include "triax/quality/still_sample_stream.hpp"

namespace triax::cli {
namespace {

// A text recording's magnetometer and accelerometer in one read, when it has both: the
// check of the angle between gravity and the field needs them together, and one read of
// the file costs half of two. The magnetometer's rows go to the calibrator as they arrive,
// while the next are parsed; of both sensors only the samples the check may need are kept
// (`accel` calibrating the accelerometer for it, when given). Otherwise nothing (the
// magnetometer is then streamed).
struct MagWithAccel {
  MagCalibrator calibrator;
  StillSampleStream kept;
  std::optional<StillSamples> still;  // found while the fit runs; none: the check reads the file again
};
std::optional<MagWithAccel> read_mag_with_accel(const std::string& path, const InputFlags& in,
                                                const MagCalibratorOptions& options, const Calibration* accel) {
  if (io::is_npy_path(path) || io::is_log(path)) return std::nullopt;
  auto both = load_options(in, Sensor::magnetometer, {Sensor::accelerometer, Sensor::magnetometer});
  if (!both) return std::nullopt;
  ProgressLine progress(path);
  both->progress = progress.callback();
  MagWithAccel out{MagCalibrator(options), StillSampleStream(accel), std::nullopt};
  constexpr Sensor sensors[] = {Sensor::accelerometer, Sensor::magnetometer};
  auto read = io::stream_text_sensors(path, sensors, *both, [&](std::span<const Samples> blocks, std::size_t expected) {
    out.calibrator.add(blocks[1]);
    out.kept.add(blocks[0], blocks[1], expected);
  });
  if (!read) return std::nullopt;  // the streamed read says what is wrong with the magnetometer's columns
  return out;
}

// The trusted magnetometer calibration, read with the accelerometer beside it into
// `with_accel` where the file has one (`accel` calibrating it for the check, when given),
// else streamed from the file (bounded memory for any length, with the share of the sphere
// covered in the progress line).
Expected<CalibrationRun> calibrate_mag_streamed(const std::string& path, const InputFlags& in, const MagFlags& m,
                                                const FitOptions& fit, const Calibration* accel,
                                                std::optional<MagWithAccel>& with_accel) {
  auto options = mag_options(m, fit);
  if (!options) return options.error();
  if ((with_accel = read_mag_with_accel(path, in, *options, accel))) {
    // The check's still samples need the accelerometer only: found on the other core while
    // the fit, which keeps it busy only part of the time, runs.
    auto still = std::async(std::launch::async, [&] { return with_accel->kept.finish(); });
    auto run = mag_calibration_run(with_accel->calibrator.finish(), path, fit);
    with_accel->still = still.get();
    return run;
  }
  auto load = load_options(in, Sensor::magnetometer, {Sensor::magnetometer});
  if (!load) return load.error();
  load->read_time = false;
  MagCalibrator calibrator(*options);
  std::atomic<int> covered{0};
  std::atomic<std::size_t> seen{0};
  const bool show = m.progress || stderr_is_terminal();
  auto last = std::chrono::steady_clock::now();
  bool shown = false;
  if (show) {
    load->progress = [&](std::uint64_t done, std::uint64_t total) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last < std::chrono::milliseconds(200) && done < total) return;
      last = now;
      shown = true;
      const double pct = total > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0;
      // A turn about one axis covers no sphere: its coverage comes with the fit.
      if (options->planar) {
        std::fprintf(err_stream(), "\rreading %s: %5.1f%%, %zu samples", path.c_str(), pct, seen.load());
      } else {
        std::fprintf(err_stream(), "\rreading %s: %5.1f%%, %zu samples, coverage %d/80 cells", path.c_str(), pct,
                     seen.load(), covered.load());
      }
      std::fflush(err_stream());
    };
  }
  auto s = io::stream_sensor(path, Sensor::magnetometer, *load, [&](const io::SampleBlock& block) {
    calibrator.add(block.x);
    covered = calibrator.covered_cells();
    seen = calibrator.seen();
  });
  if (shown) std::fprintf(err_stream(), stderr_is_terminal() ? "\r\033[K" : "\n");
  if (!s) return s.error();
  return mag_calibration_run(calibrator.finish(), path, fit);
}

// The gyroscope's full A from revolutions of a known angle (Ferraris' protocol), with the
// accelerometer read beside it for the turns' axes.
// The turns' annotation, where there is one: imucal's section list, or a label column.
struct TurnSections {
  std::string json;
  std::string column;
};

Expected<CalibrationRun> calibrate_gyro_turns(const std::string& path, const InputFlags& in, KnownTurnOptions options,
                                              const TurnSections& sections, std::vector<KnownTurn>& turns) {
  auto load = load_options(in, Sensor::gyroscope, {Sensor::gyroscope, Sensor::accelerometer});
  if (!load) return load.error();
  auto rec = io::load_recording(path, *load);
  if (!rec) return rec.error();
  if (!sections.json.empty()) {
    auto list = io::read_sections_json(sections.json);
    if (!list) return list.error();
    options.sections = std::move(*list);
  } else if (!sections.column.empty()) {
    auto list = io::sections_from_label_column(path, sections.column, rec->size());
    if (!list) return list.error();
    options.sections = std::move(*list);
  }
  auto fit = calibrate_gyro_known_turns(*rec, options);
  if (!fit) return fit.error().prefixed(path + ": ");
  CalibrationRun run;
  run.calibration = std::move(fit->gyroscope);
  run.detection = std::move(fit->detection);
  run.method_reason = fmt::format("{} turns of {:g} deg found, the accelerometer's axes {}", fit->turns.size(),
                                  std::abs(options.angle_deg), fit->accelerometer ? "from its six faces" : "as given");
  turns = std::move(fit->turns);
  return run;
}

void print_turns(const std::vector<KnownTurn>& turns, const Calibration& cal) {
  for (const auto& t : turns) {
    fmt::print(out_stream(),
               "  turn {:.1f}-{:.1f} s about ({:+.3f}, {:+.3f}, {:+.3f}), {} step{}: {:+g} deg, fitted {:+.2f}\n",
               t.begin_s, t.end_s, t.axis.x(), t.axis.y(), t.axis.z(), t.steps, t.steps == 1 ? "" : "s",
               t.angle_rad * 180 / M_PI, t.fitted_angle_rad * 180 / M_PI);
  }
  if (cal.A_std) fmt::print(out_stream(), "  A standard error =\n{}", matrix_text(*cal.A_std, 6));
}

// `triax calibrate`'s flags, every sensor's: each sensor uses its own (flag_scope refuses the rest).
struct CalibrateFlags {
  std::string sensor;
  std::string input;
  std::string output;
  std::string method = "auto";
  double gravity = 1.0;
  double field = 0.0;
  std::string field_unit;
  std::string gyro_unit = "input units";
  bool no_center = false;
  bool update = false;
  std::vector<std::string> wmm;
  int max_iterations = 100;
  double turn_angle = 360.0;
  double turn_angle_std = 1.0;
  TurnSections sections;
  std::string turn_axes = "measured";
  InputFlags in;
  StaticOptions still;
  MagFlags mag;
  ImuFlags imu;
  ThermalFlags thermal;
  ExportFlags exported;
};

// The outputs of one sensor's calibration: CAL.json (`file`: the one --update merges into),
// the check of the field against gravity, the summary, and the export.
int write_outputs(const CalibrateFlags& f, io::CalibrationFile file, CalibrationRun& run, Sensor sensor,
                  const std::string& field_source, const std::optional<MagWithAccel>& with_accel,
                  const std::vector<KnownTurn>& found_turns, bool turns) {
  Calibration& cal = run.calibration;
  cal.options["input"] = f.input;
  cal.input_unit = f.exported.raw_units[sensor];
  if (cal.input_unit.empty()) record_log_sensor(f.input, f.in, sensor, cal);
  cal.options["method_requested"] = f.method;
  if (!field_source.empty()) cal.options["field_source"] = field_source;
  if (run.detection) {
    cal.options["min_static_s"] = fmt::format("{}", f.still.min_static_s);
    cal.options["static_threshold"] = fmt::format("{}", f.still.threshold_factor);
  }

  if (sensor == Sensor::magnetometer) {
    const auto& accel = file[Sensor::accelerometer];
    const Calibration* accel_cal = accel ? &*accel : nullptr;
    // li's sums over the magnetometer, where the calibrator took them.
    const QuadricScatter* scatter = with_accel ? &with_accel->calibrator.scatter() : nullptr;
    if (with_accel && with_accel->still) {
      const StillSampleStream& kept = with_accel->kept;
      add_gravity_field_angle(kept.accelerometer(), kept.magnetometer(), cal, accel_cal, scatter, &*with_accel->still);
    } else {
      // The accelerometer beside it, when the file has one, checks the fit independently
      // (read again where the samples kept in the first read could not decide its still ones).
      auto both = load_options(f.in, Sensor::magnetometer, {Sensor::accelerometer, Sensor::magnetometer});
      if (both && !io::is_npy_path(f.input)) {
        both->only_required = true;
        both->read_time = false;
        if (auto rec = io::load_recording(f.input, *both)) add_gravity_field_angle(*rec, cal, accel_cal, scatter);
      }
    }
  }
  file[sensor] = cal;
  ExportRecording recording;
  recording.in.fill(f.in);
  recording.paths[sensor] = f.input;
  if (f.output.empty()) {
    for (const auto& w : cal.warnings) warn(w);
    if (!f.exported.target.empty()) return run_export(file, f.exported, recording, f.input);
    fmt::print(out_stream(), "{}", io::to_json(file));
    return kExitOk;
  }
  if (auto s = io::write_calibration(f.output, file); !s) return fail(s.error());
  print_calibration_summary(run, f.input);
  if (turns) print_turns(found_turns, cal);
  if (!field_source.empty()) fmt::print(out_stream(), "  field from {}\n", field_source);
  fmt::print(out_stream(), "  written to {}\n", f.output);
  if (!f.exported.target.empty()) return run_export(file, f.exported, recording, f.output);
  return kExitOk;
}

// accel, gyro or mag: the calibration, then its outputs.
int calibrate_sensor(CalibrateFlags& f, const CLI::App& app, Sensor sensor, Method method,
                     const std::string& field_source, const std::string& field_unit) {
  CalibrateOptions co;
  co.method = method;
  co.still = f.still;
  co.fit.center = !f.no_center;
  co.fit.max_iterations = f.max_iterations;
  switch (sensor) {
    case Sensor::accelerometer:
      co.fit.reference = f.gravity;
      co.fit.unit = accel_unit(f.gravity);
      break;
    case Sensor::magnetometer:
      co.fit.reference = f.field;
      co.fit.unit = field_unit;
      break;
    case Sensor::gyroscope:
      co.fit.unit = f.gyro_unit;
      break;
  }
  const bool turns = app.count("--turn-angle") > 0;
  if (!turns && (app.count("--sections") > 0 || app.count("--sections-column") > 0)) {
    return fail(Error{"--sections and --sections-column name the turns of calibrate gyro --turn-angle"});
  }
  if (app.count("--sections") > 0 && app.count("--sections-column") > 0) {
    return fail(Error{"--sections and --sections-column: give one of them"});
  }
  std::vector<KnownTurn> found_turns;
  const bool trusted_mag = sensor == Sensor::magnetometer && (method == Method::automatic || method == Method::ml);
  // The file --update merges into: read first, for its accelerometer's calibration (the
  // magnetometer's check against gravity uses it).
  io::CalibrationFile file;
  if (f.update && std::filesystem::exists(f.output)) {
    auto existing = io::read_calibration(f.output);
    if (!existing) return fail(existing.error());
    file = std::move(*existing);
  }
  std::optional<MagWithAccel> with_accel;  // the magnetometer's file, read with its accelerometer
  auto run = [&]() -> Expected<CalibrationRun> {
    if (trusted_mag) {
      const auto& accel = file[Sensor::accelerometer];
      return calibrate_mag_streamed(f.input, f.in, f.mag, co.fit, accel ? &*accel : nullptr, with_accel);
    }
    if (turns) {
      KnownTurnOptions k;
      k.angle_deg = f.turn_angle;
      k.angle_std_deg = f.turn_angle_std;
      k.still = f.still;
      k.unit = app.count("--gyro-unit") > 0 ? f.gyro_unit : "rad/s";
      k.input_unit = f.exported.raw_units[Sensor::gyroscope];
      if (f.turn_axes != "measured" && f.turn_axes != "ideal") {
        return Error{fmt::format("--turn-axes {}: expected measured or ideal", f.turn_axes)};
      }
      k.ideal_axes = f.turn_axes == "ideal";
      return calibrate_gyro_turns(f.input, f.in, k, f.sections, found_turns);
    }
    auto rec = load_for(f.input, f.in, sensor);
    if (!rec) return rec.error();
    auto done = calibrate(*rec, sensor, co);
    if (done) done->calibration.temperature = mean_temperature(*rec);
    return done;
  }();
  if (!run) return fail(run.error());
  return write_outputs(f, std::move(file), *run, sensor, field_source, with_accel, found_turns, turns);
}

// The checks every sensor shares, then calibrate thermal, calibrate imu or one sensor.
int run_calibrate(CalibrateFlags& f, const CLI::App& app) {
  const bool imu = f.sensor == "imu";
  const auto sensor = sensor_from_string(f.sensor);
  if (sensor || imu || f.sensor == "thermal") {
    if (auto apply = check_flags_apply(app, f.sensor); !apply) return fail(apply.error());
  }
  if (f.update && f.output.empty()) return fail(Error{"--update needs -o FILE"});
  if (f.sensor == "thermal") {
    return calibrate_thermal_command({f.input, f.in, f.still, f.thermal, f.output, f.update, f.exported});
  }
  if (!sensor && !imu) {
    return fail(Error{fmt::format("sensor \"{}\": expected accel, gyro, mag, imu or thermal", f.sensor)});
  }
  if (!imu && f.input.empty()) return fail(Error{"calibrate: FILE is required"});
  const auto method = method_from_string(f.method);
  if (!method) {
    return fail(
        Error{fmt::format("--method {}: expected one of auto, bias, six-position, norm, li, merayo, "
                          "frosio, ml",
                          f.method)});
  }
  if (!(f.gravity > 0) || !std::isfinite(f.gravity)) {
    return fail(Error{fmt::format("--gravity {}: expected a value > 0", f.gravity)});
  }
  auto field = choose_field(f.field, f.field_unit, f.wmm);
  if (!field) return fail(field.error());
  f.field = field->strength;
  const std::string& field_source = field->source;
  const std::string& field_unit = field->unit;
  if (imu) {
    if (app.count("--turn-angle") > 0) f.imu.turn_angle = f.turn_angle;
    f.imu.turn_angle_std = f.turn_angle_std;
    ImuRequest r;
    r.input = f.input;
    r.in = f.in;
    r.still = f.still;
    r.gravity = f.gravity;
    r.mag_fit.reference = f.field;
    r.mag_fit.unit = field_unit;
    r.mag_fit.max_iterations = f.max_iterations;
    r.mag = f.mag;
    r.imu = f.imu;
    r.output = f.output;
    r.update = f.update;
    r.field_source = field_source;
    r.exported = f.exported;
    return calibrate_imu_command(r);
  }
  return calibrate_sensor(f, app, *sensor, *method, field_source, field_unit);
}

}  // namespace

Command add_calibrate_command(CLI::App& root) {
  auto f = std::make_shared<CalibrateFlags>();
  CLI::App* app = root.add_subcommand("calibrate", "Calibrate one sensor from a recording");
  app->footer(
      "Methods: accel: auto, six-position, norm, li, merayo, frosio; gyro: auto, bias; mag: auto, li, merayo, frosio, "
      "ml (the default: li refined geometrically, with coverage, model choice and bounds).\n"
      "Example: triax calibrate accel six.csv -o cal.json --gravity 9.80665\n"
      "         triax calibrate imu --accel acc.txt --gyro gyro.txt --gravity 9.81744 -o cal.json\n"
      "         triax calibrate mag tumble.csv -o cal.json --update\n"
      "         triax calibrate thermal warmup.csv -o cal.json --update\n"
      "         triax calibrate mag flight.ulg --stream sensor_mag -o cal.json --export px4 --export-file mag.params");
  app->add_option("SENSOR", f->sensor,
                  "accel, gyro, mag, imu (all three from one multi-pose recording) or thermal (bias against "
                  "temperature from a still warm-up)")
      ->required();
  app->add_option("FILE", f->input, "Recording (CSV, TSV or whitespace-separated; .npy for mag)");
  app->add_option("-o,--output", f->output, "Write the calibration here (default: print JSON)");
  app->add_option("--method", f->method, "Calibration method")->capture_default_str();
  app->add_option("--gravity", f->gravity, "Gravity in the output unit: 1 for g, 9.80665 for m/s^2")
      ->capture_default_str();
  app->add_option("--field", f->field, "Field strength in the output unit (default: estimated from the fit)");
  app->add_option("--field-unit", f->field_unit,
                  "Unit of --field (uT, nT, mT, T, G, mG for the sanity bounds; any name for the record)");
  app->add_option("--field-from-wmm", f->wmm,
                  "LAT LON ALT DATE: the field strength from the World Magnetic Model 2025 (degrees, metres above "
                  "the WGS84 ellipsoid, YYYY-MM-DD); in --field-unit, uT by default")
      ->expected(4);
  app->add_option("--gyro-unit", f->gyro_unit, "Name of the gyroscope's unit, for the record")->capture_default_str();
  app->add_flag("--no-center", f->no_center, "Do not remove the sample mean before fitting (the paper's 'without')");
  app->add_flag("--update", f->update, "Merge into an existing output file instead of replacing it");
  app->add_option("--max-iterations", f->max_iterations, "Iterative methods")->capture_default_str();
  app->add_option("--turn-angle", f->turn_angle,
                  "gyro, imu: the angle of each turn about the vertical between still poses (Ferraris' revolutions: "
                  "360), for the full A in rad/s (--gyro-unit deg/s for deg/s); the sense is read from the data");
  app->add_option("--turn-angle-std", f->turn_angle_std,
                  "gyro: how far a turn may end from where it began, degrees (by eye against an edge)")
      ->capture_default_str();
  app->add_option("--sections", f->sections.json,
                  "gyro --turn-angle: imucal's section list, {name: {start, end}} in rows (0-based, end exclusive): "
                  "x_p ... z_a the still faces, x_rot, y_rot, z_rot the turns");
  app->add_option("--turn-axes", f->turn_axes,
                  "gyro --turn-angle: measured (the up direction each face shows: the device turns about the "
                  "vertical) or ideal (the accelerometer's own axes, as imucal assumes)")
      ->capture_default_str();
  app->add_option("--sections-column", f->sections.column,
                  "gyro --turn-angle: a column of section names (imucal's annotated example: part)");
  add_input_flags(app, f->in);
  add_static_flags(app, f->still);
  add_mag_flags(app, f->mag);
  add_imu_flags(app, f->imu);
  add_thermal_flags(app, f->thermal);
  app->add_option("--export", f->exported.target,
                  "Also write the calibration for ardupilot, px4, kalibr or ros (see triax export)");
  app->add_option("--export-file", f->exported.output, "The --export file (default: standard output)");
  add_export_flags(app, f->exported, "--export-instance");
  return {app, [f, app]() -> int { return run_calibrate(*f, *app); }};
}

}  // namespace triax::cli
