// The IEEE Std 952 noise terms of a rate sensor and their Allan variance:
//
//   sigma^2(tau) = 3 Q^2 / tau^2          quantisation (Q in input unit * s)
//                + N^2 / tau              angle / velocity random walk (unit / sqrt(Hz))
//                + (2 ln 2 / pi) B^2      bias instability, flicker (unit)
//                + K^2 tau / 3            rate random walk (unit * sqrt(Hz))
//                + R^2 tau^2 / 2          rate ramp (unit / s)
//
// so that sigma reads N at tau = 1 s on the -1/2 slope, K at tau = 3 s on the +1/2
// slope, and 0.664 B on the flat part.
#pragma once

#include <array>
#include <string_view>

namespace triax {

// Named as they print (IEEE 952): random_walk is the angle (or velocity) random walk of white
// rate noise, bias_instability the flicker floor, rate_random_walk the random walk of the rate.
enum class NoiseTerm { quantization, random_walk, bias_instability, rate_random_walk, rate_ramp };
inline constexpr NoiseTerm kNoiseTerms[] = {NoiseTerm::quantization, NoiseTerm::random_walk,
                                            NoiseTerm::bias_instability, NoiseTerm::rate_random_walk,
                                            NoiseTerm::rate_ramp};
std::string_view to_string(NoiseTerm term);
// Log-log slope of the term's deviation: -1, -1/2, 0, +1/2, +1.
double slope(NoiseTerm term);
// sigma^2(tau) of the term for coefficient 1.
double unit_variance(NoiseTerm term, double tau);

struct NoiseCoefficients {
  std::array<double, 5> value{};  // indexed by NoiseTerm
  double& operator[](NoiseTerm t) { return value[static_cast<int>(t)]; }
  double operator[](NoiseTerm t) const { return value[static_cast<int>(t)]; }
  double variance(double tau) const;
};

}  // namespace triax
