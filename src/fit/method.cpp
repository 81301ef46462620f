#include "triax/fit/method.hpp"

#include <fmt/format.h>

#include <cmath>

#include "option_checks.hpp"

namespace triax {

std::string_view to_string(Method method) {
  switch (method) {
    case Method::automatic:
      return "auto";
    case Method::bias:
      return "bias";
    case Method::six_position:
      return "six-position";
    case Method::norm:
      return "norm";
    case Method::li:
      return "li";
    case Method::merayo:
      return "merayo";
    case Method::frosio:
      return "frosio";
    case Method::ml:
      return "ml";
  }
  return "?";
}

std::optional<Method> method_from_string(std::string_view name) {
  for (Method m : {Method::automatic, Method::bias, Method::six_position, Method::norm, Method::li, Method::merayo,
                   Method::frosio, Method::ml}) {
    if (name == to_string(m)) return m;
  }
  return std::nullopt;
}

std::vector<Method> methods_for(Sensor sensor) {
  switch (sensor) {
    case Sensor::accelerometer:
      return {Method::automatic, Method::six_position, Method::norm, Method::li, Method::merayo, Method::frosio};
    case Sensor::gyroscope:
      return {Method::automatic, Method::bias};
    case Sensor::magnetometer:
      return {Method::automatic, Method::li, Method::merayo, Method::frosio, Method::ml};
  }
  return {};
}

Calibration new_calibration(Sensor sensor, std::string_view method, const FitOptions& options, double reference) {
  Calibration cal;
  cal.sensor = sensor;
  cal.method = std::string(method);
  cal.centered = options.center;
  cal.reference = reference;
  cal.reference_estimated = !(options.reference > 0);
  cal.unit = options.unit;
  return cal;
}

Status FitOptions::validate() const {
  if (!(reference >= 0) || !std::isfinite(reference)) {
    return Error{
        fmt::format("the reference magnitude {} (gravity or field): expected a finite number > 0, or 0 for "
                    "the default (1 g; the field estimated)",
                    reference)};
  }
  return detail::check_iterations(max_iterations);
}

}  // namespace triax
