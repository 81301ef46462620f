// The calibration methods and the options they share.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/sensor.hpp"

namespace triax {

enum class Method {
  automatic,     // six-position or norm (accelerometer), ml (magnetometer), bias (gyroscope)
  bias,          // gyroscope: mean of the still samples
  six_position,  // accelerometer: linear least squares against +-g on the axes
  norm,          // accelerometer: |A (a - b)| = g over arbitrary poses, Ceres
  li,            // Li & Griffiths 2004 ellipsoid-specific fit
  merayo,        // Merayo et al. 2000 scalar calibration
  frosio,        // Frosio et al. 2009 Gauss-Newton from the identity
  ml,            // magnetometer: li refined geometrically, with coverage, model choice and bounds
};

std::string_view to_string(Method method);
std::optional<Method> method_from_string(std::string_view name);
// The methods that make sense for a sensor, "auto" first.
std::vector<Method> methods_for(Sensor sensor);

struct FitOptions {
  bool center = true;        // remove the sample mean first (the paper's finding), add it back to b
  double reference = 0.0;    // expected |x_hat| (gravity, field); 0: estimate (magnetometer only)
  std::string unit;          // unit of x_hat, for the record
  int max_iterations = 100;  // iterative methods

  Status validate() const;
};

// A result with the fields every method fills the same way.
Calibration new_calibration(Sensor sensor, std::string_view method, const FitOptions& options, double reference);

}  // namespace triax
