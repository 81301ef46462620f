// triax: calibrate accelerometers, gyroscopes and magnetometers without extra equipment.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <vector>

#include "cli_common.hpp"
#include "triax/core/version.hpp"

int main(int argc, char** argv) {
  using namespace triax::cli;
  CLI::App app{
      fmt::format("triax {}: IMU calibration without extra equipment ({})", triax::kVersion, triax::kConvention)};
  app.set_version_flag("--version", std::string(triax::kVersion));
  app.require_subcommand(1);
  app.footer("Example: triax demo    |    triax calibrate mag rec.csv -o cal.json    |    triax COMMAND --help");
  std::string line = "triax";
  for (int k = 1; k < argc; ++k) line += std::string(" ") + argv[k];
  set_command_line(line);
  std::vector<Command> commands = {add_calibrate_command(app), add_static_command(app),  add_apply_command(app),
                                   add_evaluate_command(app),  add_compare_command(app), add_simulate_command(app),
                                   add_demo_command(app),      add_allan_command(app),   add_report_command(app)};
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
