// triax calibrate accel|gyro|mag FILE -o CAL.json
#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "cli_common.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/io/calibration_json.hpp"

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
  for (const auto& w : c.warnings) warn(w);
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
    int max_iterations = 100;
    InputFlags in;
    StaticOptions still;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("calibrate", "Calibrate one sensor from a recording");
  app->footer(
      "Methods: accel: auto, six-position, norm, li, merayo, frosio; gyro: auto, bias; mag: auto, li, merayo, frosio, "
      "ml (li + geometric refinement).\n"
      "Example: triax calibrate accel six.csv -o cal.json --gravity 9.80665\n"
      "         triax calibrate mag tumble.csv -o cal.json --update");
  app->add_option("SENSOR", f->sensor, "accel, gyro or mag")->required();
  app->add_option("FILE", f->input, "Recording (CSV, TSV or whitespace-separated)")->required();
  app->add_option("-o,--output", f->output, "Write the calibration here (default: print JSON)");
  app->add_option("--method", f->method, "Calibration method")->capture_default_str();
  app->add_option("--gravity", f->gravity, "Gravity in the output unit: 1 for g, 9.80665 for m/s^2")
      ->capture_default_str();
  app->add_option("--field", f->field, "Field strength in the output unit (default: estimated from the fit)");
  app->add_option("--field-unit", f->field_unit, "Name of the unit of --field, for the record (e.g. uT)");
  app->add_option("--gyro-unit", f->gyro_unit, "Name of the gyroscope's unit, for the record")->capture_default_str();
  app->add_flag("--no-center", f->no_center, "Do not remove the sample mean before fitting (the paper's 'without')");
  app->add_flag("--update", f->update, "Merge into an existing output file instead of replacing it");
  app->add_option("--max-iterations", f->max_iterations, "Iterative methods")->capture_default_str();
  add_input_flags(app, f->in);
  add_static_flags(app, f->still);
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
        auto rec = load_for(f->input, f->in, *sensor);
        if (!rec) return fail(rec.error());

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
        auto run = calibrate(*rec, *sensor, co);
        if (!run) return fail(run.error());
        Calibration& cal = run->calibration;
        cal.options["input"] = f->input;
        cal.options["method_requested"] = f->method;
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
        fmt::print("  written to {}\n", f->output);
        return kExitOk;
      }};
}

}  // namespace triax::cli
