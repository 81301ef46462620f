// triax: calibrate accelerometers, gyroscopes and magnetometers without extra equipment.
#include <unistd.h>

#include <string>
#include <string_view>
#include <vector>

#include "run_cli.hpp"
#include "triax/io/atomic_file.hpp"

int main(int argc, char** argv) {
  // "-o -" puts the output on standard output: the messages go to standard error instead.
  for (int k = 1; k + 1 < argc; ++k) {
    const std::string_view flag = argv[k];
    if ((flag == "-o" || flag == "--output") && std::string_view(argv[k + 1]) == "-") {
      const int data = ::dup(STDOUT_FILENO);
      if (data >= 0 && ::dup2(STDERR_FILENO, STDOUT_FILENO) >= 0) triax::io::set_standard_output_fd(data);
      break;
    }
  }
  return triax::cli::run_cli(std::vector<std::string>(argv + 1, argv + argc));
}
