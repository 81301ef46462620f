#include "triax/noise/noise_fit.hpp"

#include <Eigen/Dense>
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

double chi_square_quantile(double p, double k) {
  // Bisection on the CDF P(k/2, x/2): monotone, and plenty fast for a handful of calls.
  double lo = 0.0, hi = std::max(1.0, k);
  while (gamma_p(k / 2, hi / 2) < p) hi *= 2;
  for (int i = 0; i < 200; ++i) {
    const double mid = (lo + hi) / 2;
    (gamma_p(k / 2, mid / 2) < p ? lo : hi) = mid;
    if (hi - lo < 1e-12 * hi) break;
  }
  return (lo + hi) / 2;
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
    case NoiseTerm::white:  // white frequency
      edf = (3 * (N - 1) / (2 * m) - 2 * (N - 2) / N) * 4 * m * m / (4 * m * m + 5);
      break;
    case NoiseTerm::flicker:  // flicker frequency
      edf = m_factor == 1 ? 2 * (N - 2) * (N - 2) / (2.3 * N - 4.9) : 5 * N * N / (4 * m * (N + 3 * m));
      break;
    case NoiseTerm::random_walk:  // random-walk frequency; also used for the ramp
    case NoiseTerm::ramp:
      edf = (N - 2) / m * ((N - 1) * (N - 1) - 3 * m * (N - 1) + 4 * m * m) / ((N - 3) * (N - 3));
      break;
  }
  return std::max(edf, 1.0);
}

NoiseFit fit_noise(const std::vector<double>& tau, const std::vector<double>& adev, const std::vector<std::size_t>& m,
                   std::size_t samples) {
  NoiseFit fit;
  std::vector<std::size_t> use;
  for (std::size_t k = 0; k < tau.size(); ++k) {
    if (adev[k] > 0 && std::isfinite(adev[k])) use.push_back(k);
  }
  const auto terms = static_cast<int>(std::size(kNoiseTerms));
  // Weighted non-negative least squares by enumerating the active sets (5 terms: 31),
  // iteratively reweighted: each point's standard error is sigma^2 sqrt(2 / edf) of the
  // *model* (the measured value would favour points that happen to fall low) with the
  // edf of the noise the model says dominates there; the first round uses the data.
  Eigen::VectorXd best = Eigen::VectorXd::Zero(terms);
  std::vector<double> scale(use.size()), fit_edf(use.size());
  for (std::size_t r = 0; r < use.size(); ++r) {
    scale[r] = adev[use[r]] * adev[use[r]];
    fit_edf[r] = allan_edf(NoiseTerm::white, samples, m[use[r]]);
  }
  for (int round = 0; round < 4; ++round) {
    double best_cost = std::numeric_limits<double>::infinity();
    Eigen::VectorXd next = best;
    for (int mask = 1; mask < (1 << terms); ++mask) {
      std::vector<int> active;
      for (int t = 0; t < terms; ++t) {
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
      if (!c.allFinite() || c.minCoeff() < 0) continue;
      const double cost = (X * c - y).squaredNorm();
      if (cost < best_cost) {
        best_cost = cost;
        next.setZero();
        for (std::size_t a = 0; a < active.size(); ++a) next[active[a]] = c[static_cast<Eigen::Index>(a)];
      }
    }
    best = next;
    for (std::size_t r = 0; r < use.size(); ++r) {
      double total = 0, top = 0;
      int dominant = 1;
      for (int t = 0; t < terms; ++t) {
        const double v = best[t] * unit_variance(kNoiseTerms[t], tau[use[r]]);
        total += v;
        if (v > top) {
          top = v;
          dominant = t;
        }
      }
      if (total > 0) scale[r] = total;
      fit_edf[r] = allan_edf(kNoiseTerms[dominant], samples, m[use[r]]);
    }
  }
  for (int t = 0; t < terms; ++t) fit.model[kNoiseTerms[t]] = std::sqrt(best[t]);

  // Each term read off its region. The other terms' model values are subtracted, and
  // their own uncertainty widens the interval: pass 1 takes them as exact, pass 2 uses
  // pass 1's relative half-widths (100 % for terms with no region of their own).
  std::array<double, 5> uncertainty{};
  std::array<double, 5> unresolved{};  // bounds of the terms without a region
  for (int pass = 0; pass < 2; ++pass) {
    fit.parameters.clear();
    for (int t = 0; t < terms; ++t) {
      const NoiseTerm term = kNoiseTerms[t];
      NoiseParameter p;
      p.term = term;
      double best_width = std::numeric_limits<double>::infinity();
      for (std::size_t k : use) {
        const double u = unit_variance(term, tau[k]);
        const double own = best[t] * u;
        const double total = fit.model.variance(tau[k]);
        if (!(own > 0) || own < 0.5 * total) continue;
        if (!p.present) p.tau_from = tau[k];
        p.present = true;
        p.tau_to = tau[k];
        double others = 0, others_error = 0;
        for (int j = 0; j < terms; ++j) {
          if (j == t) continue;
          const double uj = unit_variance(kNoiseTerms[j], tau[k]);
          others += best[j] * uj;
          // A term the data do not resolve may still be there, up to its bound.
          others_error +=
              std::max(uncertainty[static_cast<std::size_t>(j)] * best[j], unresolved[static_cast<std::size_t>(j)]) *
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
    for (int t = 0; t < terms; ++t) {
      const NoiseParameter& p = fit.parameters[static_cast<std::size_t>(t)];
      uncertainty[static_cast<std::size_t>(t)] =
          p.present && p.value > 0 ? (p.upper * p.upper - p.lower * p.lower) / (2 * p.value * p.value) : 1.0;
      if (!p.present) {
        // The largest coefficient that keeps the model under every point's upper 95 % bound.
        double bound = std::numeric_limits<double>::infinity();
        const NoiseTerm term = kNoiseTerms[t];
        for (std::size_t k : use) {
          const double edf = allan_edf(NoiseTerm::white, samples, m[k]);
          if (edf < kMinBoundingEdf) continue;
          const double hi_var = adev[k] * adev[k] * edf / chi_square_quantile(0.025, edf);
          bound = std::min(bound, std::max(0.0, hi_var - fit.model.variance(tau[k])) / unit_variance(term, tau[k]));
        }
        unresolved[static_cast<std::size_t>(t)] = std::isfinite(bound) ? bound : 0.0;
      }
    }
  }
  return fit;
}

}  // namespace triax
