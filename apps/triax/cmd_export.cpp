// triax export ardupilot|px4|kalibr|ros CAL.json [-o FILE]: a calibration in the terms the
// target loads, with what it cannot hold and the error that leaves.
#include <fmt/format.h>

#include <memory>

#include "export_step.hpp"

namespace triax::cli {

Command add_export_command(CLI::App& root) {
  struct Flags {
    ExportFlags exported;
    std::string calibration, recording;
    InputFlags in;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand(
      "export", "Write a calibration as ArduPilot or PX4 parameters, Kalibr intrinsics or ROS parameters");
  app->footer(
      "Each target holds less than triax fits: what it drops is said, with the error that leaves, measured on\n"
      "--recording (else over all orientations).\n"
      "Example: triax export px4 cal.json -o mag.params --recording flight.ulg\n"
      "         triax export ardupilot cal.json --instance 1 --mag-raw-unit mGauss -o compass2.param");
  app->add_option("TARGET", f->exported.target, "ardupilot, px4, kalibr or ros")->required();
  app->add_option("CAL", f->calibration, "CAL.json")->required();
  app->add_option("-o,--output", f->exported.output, "File to write (default: standard output)");
  app->add_option("--recording", f->recording, "The recording to measure the dropped terms' error on");
  add_export_flags(app, f->exported, "--instance");
  // The recording's log instance goes in --stream NAME[N]: --instance is the slot here.
  add_input_flags(app, f->in, false);
  return {app, [f]() -> int {
            auto file = io::read_calibration(f->calibration);
            if (!file) return fail(file.error());
            ExportRecording recording;
            recording.in.fill(f->in);
            if (!f->recording.empty()) recording.paths.fill(f->recording);
            return run_export(*file, f->exported, recording, f->calibration);
          }};
}

}  // namespace triax::cli
