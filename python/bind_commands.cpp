// The command line in process (run_command) and the report's assets for pages made in Python.
#include "binding.hpp"
#include "output_streams.hpp"
#if TRIAX_WITH_REPORT
#include "report_assets.hpp"
#endif
#include "run_cli.hpp"

namespace triax::python {

void bind_commands(py::module_& m) {
  m.def(
      "run_command",
      [](const std::vector<std::string>& args) {
        std::string out, err;
        const int status = without_gil([&] {
          cli::CapturedOutput captured;
          const int code = cli::run_cli(args);
          out = captured.out();
          err = captured.err();
          return code;
        });
        return py::make_tuple(status, out, err);
      },
      py::arg("args"),
      "Runs a triax command in this process, as `triax ARGS...` would: (exit status, what it printed, its messages). "
      "The same code as the executable, so the same outputs to the last bit; without the GIL.");

#if TRIAX_WITH_REPORT
  m.def(
      "report_assets",
      [] {
        py::dict a;
        a["uplot_version"] = cli::assets::kUplotVersion;
        a["uplot_js"] = cli::assets::kUplotJs;
        a["uplot_css"] = cli::assets::kUplotCss;
        a["report_css"] = cli::assets::kReportCss;
        return a;
      },
      "The report's plotting library and style sheet (uPlot, vendored at build time), for pages made in Python.");
#endif
}

}  // namespace triax::python
