// triax: calibrate accelerometers, gyroscopes and magnetometers without extra equipment.
#include <signal.h>
#include <unistd.h>

#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "cli_common.hpp"
#include "run_cli.hpp"
#include "triax/io/atomic_file.hpp"
#include "triax/io/file_mapping.hpp"

namespace {

// A text file read through its mapping that shrank meanwhile (SIGBUS at the first byte it
// lost): said, with the file's name, and the exit an input error's. No output is renamed
// into place (they are written atomically); one being written may leave its temporary file
// beside it. Only async-signal-safe calls.
extern "C" void file_shrank(int) {
  const auto say = [](const char* text) { (void)!::write(STDERR_FILENO, text, std::strlen(text)); };
  const char* path = triax::io::file_being_mapped();
  say("triax: error: ");
  say(path ? path : "a file being read");
  say(": it shrank while it was read, expected it to stay as it was when opened\n");
  ::_exit(triax::cli::kExitInput);
}

}  // namespace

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
  // Text files are read through their mappings (no copy of each block), their shrinking caught.
  struct sigaction on_bus {};
  on_bus.sa_handler = file_shrank;
  if (::sigaction(SIGBUS, &on_bus, nullptr) == 0) triax::io::allow_file_mapping(true);
  return triax::cli::run_cli(std::vector<std::string>(argv + 1, argv + argc));
}
