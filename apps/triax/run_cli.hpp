// The command line's dispatch, callable in process: `triax ARGS...` without the executable.
#pragma once

#include <string>
#include <vector>

namespace triax::cli {

// Runs one command (args without the program name) and returns its exit status. Prints to
// out_stream() and err_stream(); never throws (an escaping exception is an error message and
// exit status 2, so a caller in process keeps running).
int run_cli(const std::vector<std::string>& args);

}  // namespace triax::cli
