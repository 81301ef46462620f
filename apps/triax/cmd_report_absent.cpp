// `triax report` in a build without it (TRIAX_BUILD_REPORT=OFF): the command is there, and
// says why it cannot run, rather than being unknown.
#include "cli_common.hpp"

namespace triax::cli {

Command add_report_command(CLI::App& root) {
  CLI::App* app = root.add_subcommand("report", "A self-contained HTML report (not in this build)");
  app->allow_extras();
  return {app, [] {
            return fail(
                Error{"this triax was built without the report (TRIAX_BUILD_REPORT=OFF; it needs npm at "
                      "build time to vendor its plotting library): rebuild with -DTRIAX_BUILD_REPORT=ON"});
          }};
}

}  // namespace triax::cli
