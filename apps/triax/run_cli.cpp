#include "run_cli.hpp"

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <exception>
#include <sstream>

#include "cli_common.hpp"
#include "triax/core/version.hpp"

namespace triax::cli {
namespace {

int dispatch(const std::vector<std::string>& args) {
  CLI::App app{fmt::format("triax {}: IMU calibration without extra equipment ({})", kVersion, kConvention)};
  app.set_version_flag("--version", std::string(kVersion));
  app.require_subcommand(1);
  app.footer("Example: triax demo    |    triax calibrate mag rec.csv -o cal.json    |    triax COMMAND --help");
  std::string line = "triax";
  for (std::size_t k = 0; k < args.size(); ++k) {
    // Every argument may land in a JSON output (paths, options), which holds UTF-8 only.
    if (const auto bad = first_invalid_utf8(args[k])) {
      return fail(Error{
          fmt::format("argument {} (\"{}\"): byte 0x{:02x} at position {} is not UTF-8, which the JSON outputs cannot "
                      "hold: rename the file (or give the option) in UTF-8",
                      k + 1, printable(args[k]), static_cast<unsigned char>(args[k][*bad]), *bad + 1)});
    }
    line += " " + args[k];
  }
  set_command_line(line);
  std::vector<Command> commands = {add_calibrate_command(app), add_static_command(app),  add_apply_command(app),
                                   add_evaluate_command(app),  add_compare_command(app), add_simulate_command(app),
                                   add_demo_command(app),      add_allan_command(app),   add_report_command(app),
                                   add_inspect_command(app),   add_convert_command(app), add_export_command(app),
                                   add_live_command(app)};
  // CLI11 parses the arguments last to first.
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  std::ostringstream help, complaint;
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e, help, complaint);
    std::fputs(help.str().c_str(), out_stream());
    std::fputs(complaint.str().c_str(), err_stream());
    return e.get_exit_code() == 0 ? status : kExitInput;  // help and version are not errors
  }
  for (const auto& command : commands) {
    if (command.app->parsed()) return command.run();
  }
  return kExitInput;
}

}  // namespace

int run_cli(const std::vector<std::string>& args) {
  try {
    return dispatch(args);
  } catch (const std::exception& e) {
    return fail(Error{fmt::format("internal error: {}", e.what())});
  }
}

}  // namespace triax::cli
