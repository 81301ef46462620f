#include "triax/fit/mag_determination.hpp"

#include <fmt/format.h>

#include <cmath>

namespace triax {

Status DeterminationLimits::validate() const {
  if (!(coverage >= 0 && coverage <= 1)) {
    return Error{fmt::format("coverage limit {}: expected a share of the sphere, 0..1", coverage)};
  }
  if (!(heading_error_deg > 0) || !std::isfinite(heading_error_deg)) {
    return Error{fmt::format("heading error limit {} deg: expected a value > 0", heading_error_deg)};
  }
  if (!(settle_ratio > 0) || !std::isfinite(settle_ratio)) {
    return Error{fmt::format("settling limit {}: expected a ratio to the noise > 0", settle_ratio)};
  }
  if (!(settle_share > 0 && settle_share < 1)) {
    return Error{fmt::format("settling share {}: expected a share of the samples in (0, 1)", settle_share)};
  }
  return Ok{};
}

void FitHistory::add(std::size_t samples, const Calibration& fit) {
  fits_.push_back({samples, fit});
  // Later judgements look no further back than the one this fit's own would use.
  if (const Entry* needed = earlier(samples)) fits_.erase(fits_.begin(), fits_.begin() + (needed - fits_.data()));
}

const FitHistory::Entry* FitHistory::earlier(std::size_t samples) const {
  const Entry* found = nullptr;
  for (const Entry& e : fits_) {
    if (static_cast<double>(e.samples) > share_ * static_cast<double>(samples)) break;
    found = &e;
  }
  return found;
}

Determination judge_determination(const Expected<Calibration>& fit, std::size_t samples, const FitHistory& history,
                                  const Coverage& coverage, const DeterminationLimits& limits) {
  Determination d;
  if (!coverage.missing.empty()) d.advice = turn_advice(coverage.missing.front());
  if (!fit) {
    d.lacking.push_back(fit.error().message);
    return d;
  }
  const MagnetometerQuality* q = fit->magnetometer_quality ? &*fit->magnetometer_quality : nullptr;
  if (q == nullptr || !fit->b_std) {
    d.lacking.emplace_back("the fit has no standard errors");
    return d;
  }
  if (q->coverage < limits.coverage) {
    d.lacking.push_back(
        fmt::format("coverage {:.0f} % of the sphere, below {:.0f} %", 100 * q->coverage, 100 * limits.coverage));
  }
  if (!(q->heading_error_deg <= limits.heading_error_deg)) {
    d.lacking.push_back(fmt::format("predicted heading error {:.3g} deg, above {:.3g} deg", q->heading_error_deg,
                                    limits.heading_error_deg));
  }
  const FitHistory::Entry* before = history.earlier(samples);
  if (before == nullptr || !before->fit.magnetometer_quality) {
    d.lacking.push_back(fmt::format("no fit yet on {:.0f} % of the samples or fewer, to see the rest leave it in place",
                                    100 * limits.settle_share));
  } else if (before->fit.magnetometer_quality->model != q->model) {
    d.lacking.push_back(fmt::format("the model changed between the fits on {} and {} samples ({} before, {} now)",
                                    before->samples, samples, to_string(before->fit.magnetometer_quality->model),
                                    to_string(q->model)));
  } else {
    const double spread = std::sqrt(static_cast<double>(samples) / static_cast<double>(before->samples) - 1);
    const Eigen::Vector3d move = (fit->b - before->fit.b).cwiseAbs().cwiseQuotient(fit->b_std->cwiseMax(1e-300));
    const double ratio = move.maxCoeff() / std::max(spread, 1e-300);
    if (!(ratio <= limits.settle_ratio)) {
      d.lacking.push_back(
          fmt::format("the offset still moves: {:.2g} standard errors between the fits on {} and {} "
                      "samples, {:.2g}x what the noise explains (at most {:g}x)",
                      move.maxCoeff(), before->samples, samples, ratio, limits.settle_ratio));
    }
  }
  d.determined = d.lacking.empty();
  return d;
}

}  // namespace triax
