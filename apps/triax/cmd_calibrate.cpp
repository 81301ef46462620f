// triax calibrate accel|gyro|mag FILE -o CAL.json
#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli_common.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/geo/wmm.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/sensor_stream.hpp"

namespace triax::cli {
namespace {

void print_summary(const CalibrationRun& run, const std::string& input) {
  const Calibration& c = run.calibration;
  fmt::print("{} of {}: method {}{}\n", to_string(c.sensor), input, c.method,
             run.method_reason.empty() ? "" : fmt::format(" ({})", run.method_reason));
  if (run.detection) {
    fmt::print("  {} still interval{} ({} samples); noise level from the {}\n", run.detection->intervals.size(),
               run.detection->intervals.size() == 1 ? "" : "s", c.samples, run.detection->noise_source);
  } else {
    fmt::print("  {} samples\n", c.samples);
  }
  fmt::print("  A =\n{}", matrix_text(c.A, 4));
  fmt::print("  b = {}\n", vector_text(c.b));
  if (c.b_std) fmt::print("  b standard error = {}\n", vector_text(*c.b_std));
  if (c.sensor != Sensor::gyroscope) {
    fmt::print("  reference |x_hat| = {:.6g}{} {}\n", c.reference, c.reference_estimated ? " (estimated)" : "", c.unit);
    fmt::print("  RMS of 1 - |x_hat|/ref: before {:.5f}, after {:.5f}\n", c.stats.norm_rms_before,
               c.stats.norm_rms_after);
  }
  if (c.stats.axis_rms_after) {
    fmt::print("  RMS of x_hat - expected per axis: {}\n", vector_text(*c.stats.axis_rms_after));
  }
  if (c.magnetometer) {
    const MagnetometerQuality& q = *c.magnetometer;
    fmt::print("  model {} ({})\n", q.model, q.model_reason);
    fmt::print("  coverage {:.0f} % of the sphere ({}/80 cells){}{}\n", 100 * q.coverage, q.covered_cells,
               q.missing.empty() ? "" : "; none around ", fmt::join(q.missing, ", "));
    fmt::print(
        "  fitted {} of {} samples ({} thinned in dense regions, {} screened out as outliers); {} "
        "down-weighted by the {} loss\n",
        q.samples_fitted, q.samples_seen, q.thinned, q.screened, q.downweighted, q.loss);
    fmt::print("  predicted heading error (worst case, 1 sigma): {:.3g} deg\n", q.heading_error_deg);
  }
  for (const auto& w : c.warnings) warn(w);
}

// The WMM field strength in `unit`, and a line saying where it came from.
Expected<std::pair<double, std::string>> field_from_wmm(const std::vector<std::string>& args, const std::string& unit) {
  double number[3];
  const char* names[3] = {"LAT", "LON", "ALT"};
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    number[k] = std::strtod(args[static_cast<std::size_t>(k)].c_str(), &end);
    if (end == args[static_cast<std::size_t>(k)].c_str() || *end != '\0' || !std::isfinite(number[k])) {
      return Error{
          fmt::format("--field-from-wmm {}: \"{}\" is not a number", names[k], args[static_cast<std::size_t>(k)])};
    }
  }
  auto year = geo::decimal_year(args[3]);
  if (!year) return Error{"--field-from-wmm DATE: " + year.error().message};
  auto field = geo::wmm_field(number[0], number[1], number[2] / 1000, *year);
  if (!field) return Error{"--field-from-wmm: " + field.error().message};
  const MagBounds probe = default_mag_bounds(unit);
  if (!(probe.field_max > 0)) {
    return Error{
        fmt::format("--field-from-wmm: the unit \"{}\" is not one triax can convert to (uT, nT, mT, T, G, mG)", unit)};
  }
  // The bounds are 15..95 uT in that unit: their ratio gives the unit's size.
  const double per_uT = probe.field_max / 95.0;
  const double value = field->total_nT / 1000 * per_uT;
  return std::make_pair(value, fmt::format("WMM-2025 at {} deg, {} deg, {} m on {}: F = {:.5g} {}, inclination "
                                           "{:.2f} deg, declination {:.2f} deg",
                                           number[0], number[1], number[2], args[3], value, unit,
                                           field->inclination_deg, field->declination_deg));
}

struct MagFlags {
  std::string model = "auto";
  std::string loss = "huber";
  double loss_scale = 0.0;
  std::size_t per_cell = MagCalibratorOptions{}.per_cell;
  double coverage_warning = MagCalibratorOptions{}.coverage_warning;
  bool no_bounds = false;
  std::vector<double> field_range;
  double max_offset = MagBounds{}.max_offset_ratio;
  double max_axis_ratio = MagBounds{}.max_axis_ratio;
  bool progress = false;
};

void add_mag_flags(CLI::App* app, MagFlags& m) {
  const std::string group = "Magnetometer (auto and ml)";
  app->add_option("--model", m.model, "hard (offset only), diagonal, full or auto (the simplest the data supports)")
      ->capture_default_str()
      ->group(group);
  app->add_option("--loss", m.loss, "Robust loss: none, huber or cauchy")->capture_default_str()->group(group);
  app->add_option("--loss-scale", m.loss_scale, "Loss scale in raw units (default: 3 robust sigmas of the noise)")
      ->group(group);
  app->add_option("--per-cell", m.per_cell, "Samples kept per direction cell (of 80) when thinning dense regions")
      ->capture_default_str()
      ->group(group);
  app->add_option("--coverage-warning", m.coverage_warning, "Warn when less of the sphere than this share is covered")
      ->capture_default_str()
      ->group(group);
  app->add_flag("--no-bounds", m.no_bounds, "Accept a fit outside the sanity bounds")->group(group);
  app->add_option("--field-range", m.field_range, "MIN,MAX accepted fitted field (default 15-95 uT if --field-unit)")
      ->delimiter(',')
      ->expected(2)
      ->group(group);
  app->add_option("--max-offset", m.max_offset, "Largest accepted offset, in multiples of the field")
      ->capture_default_str()
      ->group(group);
  app->add_option("--max-axis-ratio", m.max_axis_ratio, "Largest accepted ratio of the axes' scales")
      ->capture_default_str()
      ->group(group);
  app->add_flag("--progress", m.progress, "Show reading and coverage progress even when stderr is not a terminal")
      ->group(group);
}

Expected<MagCalibratorOptions> mag_options(const MagFlags& m, const FitOptions& fit) {
  MagCalibratorOptions o;
  o.fit = fit;
  if (m.model != "auto") {
    std::optional<MagModel> model;
    for (MagModel k : {MagModel::hard, MagModel::diagonal, MagModel::full}) {
      if (m.model == to_string(k)) model = k;
    }
    if (!model) return Error{fmt::format("--model {}: expected hard, diagonal, full or auto", m.model)};
    o.model = model;
  }
  const auto loss = robust_loss_from_string(m.loss);
  if (!loss) return Error{fmt::format("--loss {}: expected none, huber or cauchy", m.loss)};
  o.loss = *loss;
  if (m.loss_scale < 0 || !std::isfinite(m.loss_scale)) {
    return Error{fmt::format("--loss-scale {}: expected a value > 0", m.loss_scale)};
  }
  o.loss_scale = m.loss_scale;
  if (m.per_cell < 1) return Error{"--per-cell: expected at least 1"};
  o.per_cell = m.per_cell;
  if (!(m.coverage_warning >= 0 && m.coverage_warning <= 1)) {
    return Error{fmt::format("--coverage-warning {}: expected a share between 0 and 1", m.coverage_warning)};
  }
  o.coverage_warning = m.coverage_warning;
  o.bounds = default_mag_bounds(fit.unit);
  o.bounds.enabled = !m.no_bounds;
  if (!m.field_range.empty()) {
    if (!(m.field_range[0] > 0 && m.field_range[1] > m.field_range[0])) {
      return Error{fmt::format("--field-range {},{}: expected 0 < MIN < MAX", m.field_range[0], m.field_range[1])};
    }
    o.bounds.field_min = m.field_range[0];
    o.bounds.field_max = m.field_range[1];
  }
  if (!(m.max_offset > 0)) return Error{fmt::format("--max-offset {}: expected a value > 0", m.max_offset)};
  if (!(m.max_axis_ratio >= 1))
    return Error{fmt::format("--max-axis-ratio {}: expected a value >= 1", m.max_axis_ratio)};
  o.bounds.max_offset_ratio = m.max_offset;
  o.bounds.max_axis_ratio = m.max_axis_ratio;
  return o;
}

// The trusted magnetometer calibration, streamed from the file: bounded memory for any
// length, with the share of the sphere covered in the progress line.
Expected<CalibrationRun> calibrate_mag_streamed(const std::string& path, const InputFlags& in, const MagFlags& m,
                                                const FitOptions& fit) {
  auto options = mag_options(m, fit);
  if (!options) return options.error();
  auto load = load_options(in, Sensor::magnetometer, {Sensor::magnetometer});
  if (!load) return load.error();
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
      std::fprintf(stderr, "\rreading %s: %5.1f%%, %zu samples, coverage %d/80 cells", path.c_str(), pct, seen.load(),
                   covered.load());
      std::fflush(stderr);
    };
  }
  auto s = io::stream_sensor(path, Sensor::magnetometer, *load, [&](const Eigen::Matrix3Xd& block) {
    calibrator.add(block);
    covered = calibrator.covered_cells();
    seen = calibrator.seen();
  });
  if (shown) std::fprintf(stderr, stderr_is_terminal() ? "\r\033[K" : "\n");
  if (!s) return s.error();
  auto cal = calibrator.finish();
  if (!cal) return Error{fmt::format("{}: {}", path, cal.error().message)};
  cal->reference_estimated = !(fit.reference > 0);
  if (auto finite = check_finite(*cal); !finite) return finite.error();
  CalibrationRun run;
  run.calibration = std::move(*cal);
  run.method_reason = "li refined geometrically, with coverage, model choice and bounds";
  return run;
}

}  // namespace

Command add_calibrate_command(CLI::App& root) {
  struct Flags {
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
    InputFlags in;
    StaticOptions still;
    MagFlags mag;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("calibrate", "Calibrate one sensor from a recording");
  app->footer(
      "Methods: accel: auto, six-position, norm, li, merayo, frosio; gyro: auto, bias; mag: auto, li, merayo, frosio, "
      "ml (the default: li refined geometrically, with coverage, model choice and bounds).\n"
      "Example: triax calibrate accel six.csv -o cal.json --gravity 9.80665\n"
      "         triax calibrate mag tumble.csv -o cal.json --update");
  app->add_option("SENSOR", f->sensor, "accel, gyro or mag")->required();
  app->add_option("FILE", f->input, "Recording (CSV, TSV or whitespace-separated)")->required();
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
  add_input_flags(app, f->in);
  add_static_flags(app, f->still);
  add_mag_flags(app, f->mag);
  return {
      app, [f]() -> int {
        const auto sensor = sensor_from_string(f->sensor);
        if (!sensor) return fail(Error{fmt::format("sensor \"{}\": expected accel, gyro or mag", f->sensor)});
        const auto method = method_from_string(f->method);
        if (!method) {
          return fail(
              Error{fmt::format("--method {}: expected one of auto, bias, six-position, norm, li, merayo, "
                                "frosio, ml",
                                f->method)});
        }
        if (!(f->gravity > 0) || !std::isfinite(f->gravity)) {
          return fail(Error{fmt::format("--gravity {}: expected a value > 0", f->gravity)});
        }
        if (f->field < 0 || !std::isfinite(f->field)) {
          return fail(Error{fmt::format("--field {}: expected a value > 0", f->field)});
        }
        if (f->update && f->output.empty()) return fail(Error{"--update needs -o FILE"});
        std::string field_source;
        if (!f->wmm.empty()) {
          if (f->field > 0) return fail(Error{"--field and --field-from-wmm: give one of them"});
          auto field = field_from_wmm(f->wmm, f->field_unit.empty() ? "uT" : f->field_unit);
          if (!field) return fail(field.error());
          f->field = field->first;
          if (f->field_unit.empty()) f->field_unit = "uT";
          field_source = field->second;
        }
        CalibrateOptions co;
        co.method = *method;
        co.still = f->still;
        co.fit.center = !f->no_center;
        co.fit.max_iterations = f->max_iterations;
        switch (*sensor) {
          case Sensor::accelerometer:
            co.fit.reference = f->gravity;
            co.fit.unit = accel_unit(f->gravity);
            break;
          case Sensor::magnetometer:
            co.fit.reference = f->field;
            co.fit.unit = !f->field_unit.empty() ? f->field_unit : f->field > 0 ? "units of --field" : "input units";
            break;
          case Sensor::gyroscope:
            co.fit.unit = f->gyro_unit;
            break;
        }
        const bool trusted_mag =
            *sensor == Sensor::magnetometer && (*method == Method::automatic || *method == Method::ml);
        auto run = [&]() -> Expected<CalibrationRun> {
          if (trusted_mag) return calibrate_mag_streamed(f->input, f->in, f->mag, co.fit);
          auto rec = load_for(f->input, f->in, *sensor);
          if (!rec) return rec.error();
          return calibrate(*rec, *sensor, co);
        }();
        if (!run) return fail(run.error());
        Calibration& cal = run->calibration;
        cal.options["input"] = f->input;
        cal.options["method_requested"] = f->method;
        if (!field_source.empty()) cal.options["field_source"] = field_source;
        if (run->detection) {
          cal.options["min_static_s"] = fmt::format("{}", f->still.min_static_s);
          cal.options["static_threshold"] = fmt::format("{}", f->still.threshold_factor);
        }

        io::CalibrationFile file;
        if (f->update && std::filesystem::exists(f->output)) {
          auto existing = io::read_calibration(f->output);
          if (!existing) return fail(existing.error());
          file = std::move(*existing);
        }
        file[*sensor] = cal;
        if (f->output.empty()) {
          fmt::print("{}", io::to_json(file));
          for (const auto& w : cal.warnings) warn(w);
          return kExitOk;
        }
        if (auto s = io::write_calibration(f->output, file); !s) return fail(s.error());
        print_summary(*run, f->input);
        if (!field_source.empty()) fmt::print("  field from {}\n", field_source);
        fmt::print("  written to {}\n", f->output);
        return kExitOk;
      }};
}

}  // namespace triax::cli
