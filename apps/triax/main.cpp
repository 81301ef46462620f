// triax: calibrate accelerometers, gyroscopes and magnetometers without extra equipment.
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <string_view>
#include <vector>

#include "cli_common.hpp"
#include "triax/core/version.hpp"
#include "triax/io/atomic_file.hpp"

int main(int argc, char** argv) {
  using namespace triax::cli;
  CLI::App app{
      fmt::format("triax {}: IMU calibration without extra equipment ({})", triax::kVersion, triax::kConvention)};
  app.set_version_flag("--version", std::string(triax::kVersion));
  app.require_subcommand(1);
  app.footer("Example: triax demo    |    triax calibrate mag rec.csv -o cal.json    |    triax COMMAND --help");
  std::string line = "triax";
  for (int k = 1; k < argc; ++k) {
    // Every argument may land in a JSON output (paths, options), which holds UTF-8 only.
    if (const auto bad = first_invalid_utf8(argv[k])) {
      return fail(triax::Error{
          fmt::format("argument {} (\"{}\"): byte 0x{:02x} at position {} is not UTF-8, which the JSON outputs cannot "
                      "hold: rename the file (or give the option) in UTF-8",
                      k, printable(argv[k]), static_cast<unsigned char>(argv[k][*bad]), *bad + 1)});
    }
    line += std::string(" ") + argv[k];
  }
  set_command_line(line);
  // "-o -" puts the output on standard output: the messages go to standard error instead.
  for (int k = 1; k + 1 < argc; ++k) {
    const std::string_view flag = argv[k];
    if ((flag == "-o" || flag == "--output") && std::string_view(argv[k + 1]) == "-") {
      const int data = ::dup(STDOUT_FILENO);
      if (data >= 0 && ::dup2(STDERR_FILENO, STDOUT_FILENO) >= 0) triax::io::set_standard_output_fd(data);
      break;
    }
  }
  std::vector<Command> commands = {add_calibrate_command(app), add_static_command(app),  add_apply_command(app),
                                   add_evaluate_command(app),  add_compare_command(app), add_simulate_command(app),
                                   add_demo_command(app),      add_allan_command(app),   add_report_command(app),
                                   add_inspect_command(app),   add_convert_command(app), add_export_command(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitInput;
  }
  for (const auto& command : commands) {
    if (command.app->parsed()) return command.run();
  }
  return kExitInput;
}
