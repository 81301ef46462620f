// Reading the noise coefficients off an Allan deviation curve, with 95 % intervals.
//
// 0. Almost every MEMS sensor filters or decimates internally, which bends the curve below
//    the -1/2 line at the shortest tau (an ADIS16405 reads 22-42 % low at 0.01 s). The
//    leading points where the local slope is flatter than -1/2 beyond what their EDF allows
//    are the filtered region, left out. A filter's tail decays as 1/tau^2 in the variance
//    (first-order low-pass of time constant T: -1.5 N^2 T / tau^2 beyond 5 T; a boxcar of T:
//    -N^2 T / (3 tau^2)), the quantisation term's shape with the opposite sign: with a
//    filter found, that coefficient may be negative (the filter's tail, reported apart) and
//    the leading points where the tail is over 25 % of the white term are left out too.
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
// 4. Beside the fit, the conventional readings of datasheets, allan_variance_ros, imu_utils
//    and Kalibr's instructions, and a goodness-of-fit test of the model against the curve.
#pragma once

#include <cstddef>
#include <optional>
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

// The readings straight off the curve, as datasheets quote them (empty where the curve has
// no such region).
struct ConventionalNoise {
  std::optional<double> white_noise;       // the -1/2 line through the white region, read at 1 s
  std::optional<double> bias_instability;  // min ADEV / 0.664 (outside the filtered region)
  std::optional<double> bias_instability_tau_s;
  std::optional<double> rate_random_walk;  // the +1/2 line through the rate random walk's region, at 3 s
};

// Where the model misses the curve: points outside the model's 99.99 % chi-square band.
struct UnexplainedRange {
  double tau_from = 0.0, tau_to = 0.0;
  bool above = true;  // the curve lies above the model there
};

struct GoodnessOfFit {
  double chi_square = 0.0;  // sum over the fitted points of ((s^2 - model) / (model sqrt(2 / edf)))^2
  double dof = 0.0;         // fitted points less the model's terms
  double p_value = 1.0;     // for independent points; neighbours overlap, so a screening figure
  std::vector<UnexplainedRange> unexplained;
};

struct NoiseFit {
  NoiseCoefficients model;
  std::vector<NoiseParameter> parameters;  // one per NoiseTerm, in order
  // The sensor's own filtering at the shortest tau: points up to filtered_to_s were left out
  // (0: none found); filter_term is the 1/tau^2 coefficient of its tail (<= 0; variance s^2).
  std::size_t filtered_points = 0;
  double filtered_to_s = 0.0;
  double filter_term = 0.0;
  double fit_from_s = 0.0, fit_to_s = 0.0;  // the points the model was fitted to
  ConventionalNoise conventional;
  GoodnessOfFit goodness;

  // The fitted sigma^2(tau): the model with the filter's tail.
  double variance(double tau) const {
    return model.variance(tau) + filter_term * unit_variance(NoiseTerm::quantization, tau);
  }
};

// Equivalent degrees of freedom of an overlapping Allan variance at factor m from
// `samples` rate samples, for the noise `term` dominating there.
double allan_edf(NoiseTerm term, std::size_t samples, std::size_t m);

// Quantile p of the chi-square distribution with k (real, > 0) degrees of freedom.
double chi_square_quantile(double p, double k);

NoiseFit fit_noise(const std::vector<double>& tau, const std::vector<double>& adev, const std::vector<std::size_t>& m,
                   std::size_t samples);

}  // namespace triax
