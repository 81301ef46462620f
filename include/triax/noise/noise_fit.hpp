// Reading the noise coefficients off an Allan deviation curve, with 95 % intervals.
//
// 1. The five-term model of noise/noise_model.hpp is fitted to sigma^2(tau) by
//    non-negative weighted least squares (weights edf / sigma^4: relative errors).
// 2. A term's region is where it is at least half of the fitted model; a term with no
//    region is absent from the data.
// 3. In its region, each point gives the term as (sigma^2 - the other terms) / unit
//    variance; the point with the narrowest interval is used. The interval comes from
//    sigma^2 edf / chi^2 with the equivalent degrees of freedom of overlapping ADEV for
//    the dominant noise (NIST SP 1065 / IEEE 952, after Howe, Allan and Barnes),
//    widened by the other terms' own uncertainty (a second pass). A term is present
//    when it has a region and its interval excludes zero.
#pragma once

#include <cstddef>
#include <vector>

#include "triax/noise/noise_model.hpp"

namespace triax {

struct NoiseParameter {
  NoiseTerm term;
  bool present = false;
  double value = 0.0;  // the coefficient, e.g. N in unit / sqrt(Hz)
  double lower = 0.0;  // 95 % interval (both 0 for a term with no region)
  double upper = 0.0;
  double tau_from = 0.0, tau_to = 0.0;  // region where the term dominates
  double tau_read = 0.0;                // where it was read off
  double edf = 0.0;
};

struct NoiseFit {
  NoiseCoefficients model;
  std::vector<NoiseParameter> parameters;  // one per NoiseTerm, in order
};

// Equivalent degrees of freedom of an overlapping Allan variance at factor m from
// `samples` rate samples, for the noise `term` dominating there.
double allan_edf(NoiseTerm term, std::size_t samples, std::size_t m);

// Quantile p of the chi-square distribution with k (real, > 0) degrees of freedom.
double chi_square_quantile(double p, double k);

NoiseFit fit_noise(const std::vector<double>& tau, const std::vector<double>& adev, const std::vector<std::size_t>& m,
                   std::size_t samples);

}  // namespace triax
