#include "triax/noise/noise_model.hpp"

#include <cmath>

namespace triax {

std::string_view to_string(NoiseTerm term) {
  switch (term) {
    case NoiseTerm::quantization:
      return "quantization";
    case NoiseTerm::random_walk:
      return "random_walk";  // angle/velocity random walk: white rate noise
    case NoiseTerm::bias_instability:
      return "bias_instability";
    case NoiseTerm::rate_random_walk:
      return "rate_random_walk";
    case NoiseTerm::rate_ramp:
      return "rate_ramp";
  }
  return "?";
}

double slope(NoiseTerm term) {
  switch (term) {
    case NoiseTerm::quantization:
      return -1.0;
    case NoiseTerm::random_walk:
      return -0.5;
    case NoiseTerm::bias_instability:
      return 0.0;
    case NoiseTerm::rate_random_walk:
      return 0.5;
    case NoiseTerm::rate_ramp:
      return 1.0;
  }
  return 0.0;
}

double unit_variance(NoiseTerm term, double tau) {
  constexpr double kPi = 3.14159265358979323846;
  switch (term) {
    case NoiseTerm::quantization:
      return 3.0 / (tau * tau);
    case NoiseTerm::random_walk:
      return 1.0 / tau;
    case NoiseTerm::bias_instability:
      return 2.0 * std::log(2.0) / kPi;
    case NoiseTerm::rate_random_walk:
      return tau / 3.0;
    case NoiseTerm::rate_ramp:
      return tau * tau / 2.0;
  }
  return 0.0;
}

double NoiseCoefficients::variance(double tau) const {
  double v = 0;
  for (NoiseTerm t : kNoiseTerms) v += (*this)[t] * (*this)[t] * unit_variance(t, tau);
  return v;
}

}  // namespace triax
