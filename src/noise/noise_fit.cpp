#include "triax/noise/noise_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace triax {
namespace {

// Regularised lower incomplete gamma P(a, x): series below a + 1, continued fraction above.
double gamma_p(double a, double x) {
  if (x <= 0) return 0.0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 100000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < 1e-16 * std::abs(sum)) break;
    }
    return std::exp(log_prefix) * sum;
  }
  // Lentz's method for the continued fraction of Q(a, x).
  const double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int n = 1; n < 100000; ++n) {
    const double an = -n * (n - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-16) break;
  }
  return 1.0 - std::exp(log_prefix) * h;
}

// A point with fewer degrees of freedom has an upper bound too loose to bound anything.
constexpr double kMinBoundingEdf = 10.0;

}  // namespace

namespace {

// The standard normal quantile, by Newton's method on erfc: a starting point, so a few
// steps from 0 (each costs one erfc) are plenty.
double normal_quantile(double p) {
  double z = 0.0;
  for (int i = 0; i < 50; ++i) {
    const double f = 0.5 * std::erfc(-z / std::sqrt(2.0)) - p;
    const double density = std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI);
    const double step = f / std::max(density, 1e-300);
    z -= std::clamp(step, -2.0, 2.0);
    if (std::abs(step) < 1e-10) break;
  }
  return z;
}

}  // namespace

double chi_square_quantile(double p, double k) {
  // Newton's method on the CDF P(k/2, x/2) from the Wilson-Hilferty approximation (the cube
  // root of chi^2 / k nearly normal: within a few parts in 10^4 at k = 1, far closer above),
  // within a bracket that each step narrows (a bisection where Newton would leave it). Each
  // CDF costs O(sqrt k) for the large degrees of freedom of short averaging times, so the
  // close start matters: two or three of them instead of six.
  const double c = 2.0 / (9.0 * k);
  const double cube = 1.0 - c + normal_quantile(p) * std::sqrt(c);
  double x = cube > 0 ? k * cube * cube * cube : 0.5 * k;
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  const double log_norm = std::lgamma(k / 2) + (k / 2) * std::log(2.0);
  for (int i = 0; i < 200; ++i) {
    const double f = gamma_p(k / 2, x / 2) - p;
    (f < 0 ? lo : hi) = x;
    const double density = std::exp((k / 2 - 1) * std::log(x) - x / 2 - log_norm);
    double next = x - f / density;
    if (!(next > lo && next < hi)) next = std::isfinite(hi) ? (lo + hi) / 2 : 2 * x;
    const bool done = std::abs(next - x) < 1e-13 * x || hi - lo < 1e-13 * hi;
    x = next;
    if (done) break;
  }
  return x;
}

double allan_edf(NoiseTerm term, std::size_t samples, std::size_t m_factor) {
  // N is the number of phase points, one more than the rate samples.
  const double N = static_cast<double>(samples) + 1.0;
  const double m = static_cast<double>(m_factor);
  double edf = 0;
  switch (term) {
    case NoiseTerm::quantization:  // white phase
      edf = (N + 1) * (N - 2 * m) / (2 * (N - m));
      break;
    case NoiseTerm::random_walk:  // white frequency
      edf = (3 * (N - 1) / (2 * m) - 2 * (N - 2) / N) * 4 * m * m / (4 * m * m + 5);
      break;
    case NoiseTerm::bias_instability:  // flicker frequency
      edf = m_factor == 1 ? 2 * (N - 2) * (N - 2) / (2.3 * N - 4.9) : 5 * N * N / (4 * m * (N + 3 * m));
      break;
    case NoiseTerm::rate_random_walk:  // random-walk frequency; also used for the ramp
    case NoiseTerm::rate_ramp:
      edf = (N - 2) / m * ((N - 1) * (N - 1) - 3 * m * (N - 1) + 4 * m * m) / ((N - 3) * (N - 3));
      break;
  }
  return std::max(edf, 1.0);
}

namespace {

constexpr int kTerms = static_cast<int>(std::size(kNoiseTerms));
constexpr int kQuantization = static_cast<int>(NoiseTerm::quantization);
constexpr int kWhite = static_cast<int>(NoiseTerm::random_walk);

// sum_t c_t unit_variance(t, tau).
double model_variance(const Eigen::VectorXd& c, double tau) {
  double v = 0;
  for (int t = 0; t < kTerms; ++t) v += c[t] * unit_variance(kNoiseTerms[t], tau);
  return v;
}

// Weighted non-negative least squares over the points `use`, by enumerating the active sets
// (5 terms: 31), iteratively reweighted: each point's standard error is sigma^2 sqrt(2 / edf)
// of the *model* (the measured value would favour points that happen to fall low) with the
// edf of the noise the model says dominates there; the first round uses the data. With
// `signed_tail` the 1/tau^2 coefficient may be negative: a filter's tail.
Eigen::VectorXd weighted_fit(const std::vector<double>& tau, const std::vector<double>& adev,
                             const std::vector<std::size_t>& m, std::size_t samples,
                             const std::vector<std::size_t>& use, bool signed_tail) {
  Eigen::VectorXd best = Eigen::VectorXd::Zero(kTerms);
  std::vector<double> scale(use.size()), fit_edf(use.size());
  for (std::size_t r = 0; r < use.size(); ++r) {
    scale[r] = adev[use[r]] * adev[use[r]];
    fit_edf[r] = allan_edf(NoiseTerm::random_walk, samples, m[use[r]]);
  }
  for (int round = 0; round < 4; ++round) {
    double best_cost = std::numeric_limits<double>::infinity();
    Eigen::VectorXd next = best;
    for (int mask = 1; mask < (1 << kTerms); ++mask) {
      std::vector<int> active;
      for (int t = 0; t < kTerms; ++t) {
        if (mask & (1 << t)) active.push_back(t);
      }
      if (active.size() > use.size()) continue;
      Eigen::MatrixXd X(static_cast<Eigen::Index>(use.size()), static_cast<Eigen::Index>(active.size()));
      Eigen::VectorXd y(static_cast<Eigen::Index>(use.size()));
      for (std::size_t r = 0; r < use.size(); ++r) {
        const std::size_t k = use[r];
        const double w = std::sqrt(fit_edf[r]) / scale[r];
        for (std::size_t a = 0; a < active.size(); ++a) {
          X(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(a)) =
              w * unit_variance(kNoiseTerms[active[a]], tau[k]);
        }
        y[static_cast<Eigen::Index>(r)] = w * adev[k] * adev[k];
      }
      const Eigen::VectorXd c = X.colPivHouseholderQr().solve(y);
      if (!c.allFinite()) continue;
      bool feasible = true;
      for (std::size_t a = 0; a < active.size(); ++a) {
        const bool may_be_negative = signed_tail && active[a] == kQuantization;
        if (c[static_cast<Eigen::Index>(a)] < 0 && !may_be_negative) feasible = false;
      }
      if (!feasible) continue;
      // The model must stay positive at every point (a tail larger than the white term is no tail).
      Eigen::VectorXd trial = Eigen::VectorXd::Zero(kTerms);
      for (std::size_t a = 0; a < active.size(); ++a) trial[active[a]] = c[static_cast<Eigen::Index>(a)];
      bool positive = true;
      for (std::size_t k : use) positive = positive && model_variance(trial, tau[k]) > 0;
      if (!positive) continue;
      const double cost = (X * c - y).squaredNorm();
      if (cost < best_cost) {
        best_cost = cost;
        next = trial;
      }
    }
    best = next;
    for (std::size_t r = 0; r < use.size(); ++r) {
      double top = 0;
      int dominant = kWhite;
      for (int t = 0; t < kTerms; ++t) {
        const double v = best[t] * unit_variance(kNoiseTerms[t], tau[use[r]]);
        if (v > top) {
          top = v;
          dominant = t;
        }
      }
      const double total = model_variance(best, tau[use[r]]);
      if (total > 0) scale[r] = total;
      fit_edf[r] = allan_edf(kNoiseTerms[dominant], samples, m[use[r]]);
    }
  }
  return best;
}

// The number of leading points of `use` where the curve is flatter than -1/2 beyond what
// the EDF allows (3 standard errors of the local slope, the points' log-deviations taken
// as independent, which overstates the error of the slope: a conservative test). None when
// the run would leave fewer than 5 points: a curve flat throughout is flicker, not a filter.
std::size_t filtered_prefix(const std::vector<double>& tau, const std::vector<double>& adev,
                            const std::vector<std::size_t>& m, std::size_t samples,
                            const std::vector<std::size_t>& use) {
  std::size_t k = 0;
  while (k + 1 < use.size()) {
    const std::size_t a = use[k], b = use[k + 1];
    const double span = std::log(tau[b] / tau[a]);
    const double local = std::log(adev[b] / adev[a]) / span;
    const double ea = allan_edf(NoiseTerm::random_walk, samples, m[a]),
                 eb = allan_edf(NoiseTerm::random_walk, samples, m[b]);
    const double se = std::sqrt(1 / (2 * ea) + 1 / (2 * eb)) / span;
    if (!(local + 0.5 > 3 * se)) break;
    ++k;
  }
  return k + 5 <= use.size() ? k : 0;
}

// exp of the edf-weighted mean of log(adev * tau^-slope): the line of that slope through the
// points, as log(adev) = log(c) + slope log(tau).
std::optional<double> line_through(const std::vector<double>& tau, const std::vector<double>& adev,
                                   const std::vector<std::size_t>& m, std::size_t samples,
                                   const std::vector<std::size_t>& points, NoiseTerm term, double at) {
  double sum = 0, weight = 0;
  for (std::size_t k : points) {
    const double w = allan_edf(term, samples, m[k]);
    sum += w * std::log(adev[k] * std::pow(at / tau[k], slope(term)));
    weight += w;
  }
  if (!(weight > 0)) return std::nullopt;
  return std::exp(sum / weight);
}

}  // namespace

namespace {
NoiseFit fit_noise_scaled(const std::vector<double>& tau, const std::vector<double>& adev,
                          const std::vector<std::size_t>& m, std::size_t samples);
}  // namespace

NoiseFit fit_noise(const std::vector<double>& tau, const std::vector<double>& adev, const std::vector<std::size_t>& m,
                   std::size_t samples) {
  // The fit works in variances, whose squares overflow beyond 1e77 or so: a curve that large
  // (or that small) is fitted scaled by a power of two and scaled back, exactly.
  double largest = 0;
  for (double a : adev) {
    if (std::isfinite(a)) largest = std::max(largest, a);
  }
  if (!(largest > 1e50 || (largest > 0 && largest < 1e-50))) return fit_noise_scaled(tau, adev, m, samples);
  const double s = std::exp2(std::ceil(std::log2(largest)));
  std::vector<double> scaled(adev.size());
  for (std::size_t k = 0; k < adev.size(); ++k) scaled[k] = adev[k] / s;
  NoiseFit fit = fit_noise_scaled(tau, scaled, m, samples);
  for (double& v : fit.model.value) v *= s;
  fit.filter_term = fit.filter_term * s * s;  // in that order: 0 stays 0
  if (!std::isfinite(fit.filter_term)) fit.filter_term = -std::numeric_limits<double>::max();
  for (NoiseParameter& p : fit.parameters) p.value *= s, p.lower *= s, p.upper *= s;
  for (std::optional<double>* v :
       {&fit.conventional.white_noise, &fit.conventional.bias_instability, &fit.conventional.rate_random_walk}) {
    if (*v) **v *= s;
  }
  return fit;
}

namespace {

NoiseFit fit_noise_scaled(const std::vector<double>& tau, const std::vector<double>& adev,
                          const std::vector<std::size_t>& m, std::size_t samples) {
  NoiseFit fit;
  std::vector<std::size_t> use;
  for (std::size_t k = 0; k < tau.size(); ++k) {
    if (adev[k] > 0 && std::isfinite(adev[k])) use.push_back(k);
  }
  // 0. The sensor's filter at the shortest tau, and its tail.
  const std::size_t bent = filtered_prefix(tau, adev, m, samples, use);
  std::vector<std::size_t> fitted(use.begin() + static_cast<std::ptrdiff_t>(bent), use.end());
  Eigen::VectorXd best = weighted_fit(tau, adev, m, samples, fitted, bent > 0);
  if (bent > 0 && best[kQuantization] < 0) {
    std::size_t drop = 0;
    while (drop + 5 < fitted.size() &&
           -best[kQuantization] * unit_variance(NoiseTerm::quantization, tau[fitted[drop]]) >
               0.25 * best[kWhite] * unit_variance(NoiseTerm::random_walk, tau[fitted[drop]])) {
      ++drop;
    }
    if (drop > 0) {
      fitted.erase(fitted.begin(), fitted.begin() + static_cast<std::ptrdiff_t>(drop));
      best = weighted_fit(tau, adev, m, samples, fitted, true);
    }
  }
  if (fitted.size() < use.size()) {
    fit.filtered_points = use.size() - fitted.size();
    fit.filtered_to_s = tau[use[fit.filtered_points - 1]];
  }
  if (!fitted.empty()) fit.fit_from_s = tau[fitted.front()], fit.fit_to_s = tau[fitted.back()];
  fit.filter_term = std::min(0.0, best[kQuantization]);
  for (int t = 0; t < kTerms; ++t) fit.model[kNoiseTerms[t]] = std::sqrt(std::max(0.0, best[t]));
  const auto model_at = [&](double t) { return model_variance(best, t); };

  // Each term read off its region. The other terms' model values are subtracted, and
  // their own uncertainty widens the interval: pass 1 takes them as exact, pass 2 uses
  // pass 1's relative half-widths (100 % for terms with no region of their own).
  std::array<double, 5> uncertainty{};
  std::array<double, 5> unresolved{};  // bounds of the terms without a region
  for (int pass = 0; pass < 2; ++pass) {
    fit.parameters.clear();
    for (int t = 0; t < kTerms; ++t) {
      const NoiseTerm term = kNoiseTerms[t];
      NoiseParameter p;
      p.term = term;
      double best_width = std::numeric_limits<double>::infinity();
      for (std::size_t k : fitted) {
        const double u = unit_variance(term, tau[k]);
        const double own = best[t] * u;
        const double total = model_at(tau[k]);
        if (!(own > 0) || own < 0.5 * total) continue;
        if (!p.present) p.tau_from = tau[k];
        p.present = true;
        p.tau_to = tau[k];
        double others = 0, others_error = 0;
        for (int j = 0; j < kTerms; ++j) {
          if (j == t) continue;
          const double uj = unit_variance(kNoiseTerms[j], tau[k]);
          others += best[j] * uj;
          // A term the data do not resolve may still be there, up to its bound.
          others_error += std::max(uncertainty[static_cast<std::size_t>(j)] * std::abs(best[j]),
                                   unresolved[static_cast<std::size_t>(j)]) *
                          uj;
        }
        const double edf = allan_edf(term, samples, m[k]);
        const double var = adev[k] * adev[k];
        // The chi-square interval, widened by the other terms' whole uncertainty.
        const double own_var = var - others;
        const double lo_var = var * edf / chi_square_quantile(0.975, edf) - others - others_error;
        const double hi_var = var * edf / chi_square_quantile(0.025, edf) - others + others_error;
        const double value = std::sqrt(std::max(0.0, own_var / u));
        const double width =
            value > 0 ? (hi_var - lo_var) / (value * value * u) : std::numeric_limits<double>::infinity();
        if (width < best_width) {
          best_width = width;
          p.value = value;
          p.lower = std::sqrt(std::max(0.0, lo_var / u));
          p.upper = std::sqrt(std::max(0.0, hi_var / u));
          p.tau_read = tau[k];
          p.edf = edf;
        }
      }
      // A term whose interval reaches zero is not shown by the data.
      p.present = p.present && p.lower > 0;
      fit.parameters.push_back(p);
    }
    for (int t = 0; t < kTerms; ++t) {
      const NoiseParameter& p = fit.parameters[static_cast<std::size_t>(t)];
      uncertainty[static_cast<std::size_t>(t)] =
          p.present && p.value > 0 ? (p.upper * p.upper - p.lower * p.lower) / (2 * p.value * p.value) : 1.0;
      // The filter's tail sits in the quantisation slot: its own fitted size, not a bound.
      if (!p.present && !(t == kQuantization && best[t] < 0)) {
        // The largest coefficient that keeps the model under every point's upper 95 % bound.
        double bound = std::numeric_limits<double>::infinity();
        const NoiseTerm term = kNoiseTerms[t];
        for (std::size_t k : fitted) {
          const double edf = allan_edf(NoiseTerm::random_walk, samples, m[k]);
          if (edf < kMinBoundingEdf) continue;
          const double hi_var = adev[k] * adev[k] * edf / chi_square_quantile(0.025, edf);
          bound = std::min(bound, std::max(0.0, hi_var - model_at(tau[k])) / unit_variance(term, tau[k]));
        }
        unresolved[static_cast<std::size_t>(t)] = std::isfinite(bound) ? bound : 0.0;
      } else {
        unresolved[static_cast<std::size_t>(t)] = 0.0;
      }
    }
  }

  // 4. The conventional readings, from the curve outside the filtered region.
  const NoiseParameter& white = fit.parameters[static_cast<std::size_t>(kWhite)];
  const NoiseParameter& walk = fit.parameters[static_cast<std::size_t>(NoiseTerm::rate_random_walk)];
  const auto region = [&](const NoiseParameter& p) {
    std::vector<std::size_t> points;
    for (std::size_t k : fitted) {
      if (p.present && tau[k] >= p.tau_from && tau[k] <= p.tau_to) points.push_back(k);
    }
    return points;
  };
  if (const auto points = region(white); !points.empty()) {
    fit.conventional.white_noise = line_through(tau, adev, m, samples, points, NoiseTerm::random_walk, 1.0);
  }
  if (const auto points = region(walk); !points.empty()) {
    // sigma = K sqrt(tau / 3) on the +1/2 line: K is its value at 3 s.
    fit.conventional.rate_random_walk = line_through(tau, adev, m, samples, points, NoiseTerm::rate_random_walk, 3.0);
  }
  // The minimum over the points with at least 10 degrees of freedom: the last few factors,
  // of a handful of pairs each, scatter by a factor of two and would make it a lottery.
  std::optional<std::size_t> lowest;
  for (std::size_t k : fitted) {
    if (allan_edf(NoiseTerm::random_walk, samples, m[k]) < kMinBoundingEdf) continue;
    if (!lowest || adev[k] < adev[*lowest]) lowest = k;
  }
  if (lowest) {
    fit.conventional.bias_instability = adev[*lowest] / 0.664;
    fit.conventional.bias_instability_tau_s = tau[*lowest];
  }

  // The model against the curve: each point's variance is chi-square with its edf about
  // the model's, for the noise dominating there. The points overlap, so their chi-square sum
  // is no sum of independent terms (on curves simulated from the model it stays well below
  // its degrees of freedom): a p-value under 1e-3 is a misfit, and the ranges named are the
  // runs of points beyond 2 standard errors on one side; without it, only single points
  // outside their 99.99 % band are named.
  int active = 0;
  for (int t = 0; t < kTerms; ++t) active += best[t] != 0 ? 1 : 0;
  fit.goodness.dof = std::max(0.0, static_cast<double>(fitted.size()) - active);
  std::vector<double> z(fitted.size());
  std::vector<bool> outside(fitted.size());
  for (std::size_t r = 0; r < fitted.size(); ++r) {
    const std::size_t k = fitted[r];
    const double model = model_at(tau[k]);
    double top = 0;
    NoiseTerm dominant = NoiseTerm::random_walk;
    for (int t = 0; t < kTerms; ++t) {
      const double v = best[t] * unit_variance(kNoiseTerms[t], tau[k]);
      if (v > top) top = v, dominant = kNoiseTerms[t];
    }
    const double edf = allan_edf(dominant, samples, m[k]);
    const double var = adev[k] * adev[k];
    if (!(model > 0)) continue;  // no term fitted: nothing to test
    z[r] = (var - model) / model * std::sqrt(edf / 2);
    fit.goodness.chi_square += z[r] * z[r];
    outside[r] =
        var > model * chi_square_quantile(1 - 5e-5, edf) / edf || var < model * chi_square_quantile(5e-5, edf) / edf;
  }
  fit.goodness.p_value = fit.goodness.dof > 0 ? 1.0 - gamma_p(fit.goodness.dof / 2, fit.goodness.chi_square / 2) : 1.0;
  const bool misfit = fit.goodness.p_value < 1e-3;
  std::optional<UnexplainedRange> open;
  for (std::size_t r = 0; r < fitted.size(); ++r) {
    const bool flagged = misfit ? std::abs(z[r]) > 2 : outside[r];
    const bool above = z[r] > 0;
    if (flagged && open && open->above == above) {
      open->tau_to = tau[fitted[r]];
    } else {
      if (open) fit.goodness.unexplained.push_back(*open);
      open.reset();
      if (flagged) open = UnexplainedRange{tau[fitted[r]], tau[fitted[r]], above};
    }
  }
  if (open) fit.goodness.unexplained.push_back(*open);
  return fit;
}

}  // namespace
}  // namespace triax
