// triax convert LOG [--stream NAME] -o REC.csv: a log's stream as triax's CSV.
#include <fmt/format.h>

#include <memory>

#include "cli_common.hpp"
#include "triax/io/log_file.hpp"
#include "triax/io/recording_writer.hpp"

namespace triax::cli {

Command add_convert_command(CLI::App& root) {
  struct Flags {
    std::string input, output;
    InputFlags in;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("convert", "Write a flight log's stream as CSV (t,ax,ay,az,gx,gy,gz,...,temp)");
  app->footer(
      "Time in seconds on the log's own clock, units as triax inspect states them.\n"
      "Example: triax convert flight.ulg --stream sensor_accel[1] -o accel1.csv");
  app->add_option("LOG", f->input, "Flight log or bag (.ulg, .bin, .bag, a ROS 2 bag folder, .db3, .mcap)")->required();
  app->add_option("-o,--output", f->output, "CSV file to write ('-': standard output)")->required();
  app->add_option("--stream", f->in.stream, "The stream, NAME or NAME[N] (default: the fastest IMU stream)");
  app->add_option("--instance", f->in.instance, "The instance of --stream (default 0)");
  return {app, [f]() -> int {
            if (!io::is_log(f->input))
              return fail(Error{fmt::format("{}: not a log triax reads ({})", f->input, io::kLogFormats)});
            auto options = load_options(f->in, std::nullopt, {});
            if (!options) return fail(options.error());
            auto rec = load(f->input, *options);
            if (!rec) return fail(rec.error());
            if (auto s = io::write_recording_csv(f->output, *rec); !s) return fail(s.error());
            if (f->output != "-") {
              fmt::print(out_stream(), "{}: {} samples at {:.6g} Hz written to {}\n", f->input, rec->size(),
                         rec->rate_hz, f->output);
            }
            return kExitOk;
          }};
}

}  // namespace triax::cli
