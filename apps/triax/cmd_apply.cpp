// triax apply CAL.json IN -o OUT
#include <fmt/format.h>

#include <memory>

#include "cli_common.hpp"
#include "triax/io/apply_file.hpp"

namespace triax::cli {

Command add_apply_command(CLI::App& root) {
  struct Flags {
    std::string calibration, input, output, sensor;
    InputFlags in;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("apply", "Write a calibrated copy of a recording");
  app->footer(
      "Every other column, the header, comments and the row count are kept.\n"
      "Example: triax apply cal.json rec.csv -o rec_calibrated.csv");
  app->add_option("CAL", f->calibration, "Calibration file (CAL.json)")->required();
  app->add_option("IN", f->input, "Recording to calibrate")->required();
  app->add_option("-o,--output", f->output, "Calibrated recording")->required();
  app->add_option("--sensor", f->sensor, "The sensor of a headerless x y z file (accel, gyro, mag)");
  add_input_flags(app, f->in);
  return {app, [f]() -> int {
            auto cal = io::read_calibration(f->calibration);
            if (!cal) return fail(cal.error());
            std::optional<Sensor> primary;
            if (!f->sensor.empty()) {
              primary = sensor_from_string(f->sensor);
              if (!primary) return fail(Error{fmt::format("--sensor {}: expected accel, gyro or mag", f->sensor)});
            }
            auto options = load_options(f->in, primary, {});
            if (!options) return fail(options.error());
            auto result = io::apply_to_file(*cal, f->input, f->output, *options);
            if (!result) return fail(result.error());
            for (const auto& w : result->warnings) warn(cli_words(w));
            std::string names;
            for (Sensor s : result->applied) {
              const bool thermal =
                  std::find(result->thermal.begin(), result->thermal.end(), s) != result->thermal.end();
              names += fmt::format("{}{}{}", names.empty() ? "" : ", ", to_string(s),
                                   thermal ? " (and its temperature)" : "");
            }
            fmt::print(out_stream(), "{}: calibrated {} in {} rows, written to {}\n", f->input, names, result->rows,
                       f->output);
            return kExitOk;
          }};
}

}  // namespace triax::cli
