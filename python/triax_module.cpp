// Python bindings: numpy arrays in, the library's results out. Every library Error
// becomes a ValueError with the CLI's message; long fits run without the GIL. The parts, by
// topic, are in bind_*.cpp.
#include "binding.hpp"
#include "triax/core/version.hpp"

PYBIND11_MODULE(_triax, m) {
  using namespace triax;
  using namespace triax::python;
  m.doc() = "triax: IMU calibration without extra equipment. Convention: x_hat = A (x_m - b).";
  m.attr("__version__") = kVersion;
  m.attr("CONVENTION") = kConvention;
  bind_results(m);
  bind_reading(m);
  bind_calibration(m);
  bind_noise(m);
  bind_commands(m);
}
