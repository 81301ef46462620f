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
  if (!(tilt_error_deg > 0) || !std::isfinite(tilt_error_deg)) {
    return Error{fmt::format("tilt error limit {} deg: expected a value > 0", tilt_error_deg)};
  }
  if (!(rate_error > 0) || !std::isfinite(rate_error)) {
    return Error{fmt::format("rate error limit {}: expected a relative error > 0", rate_error)};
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

namespace {

std::string magnetometer_model(const Calibration& fit) {
  return fit.magnetometer_quality ? std::string(to_string(fit.magnetometer_quality->model)) : std::string();
}

}  // namespace

std::string settle_lacking(const Calibration& fit, std::size_t count, const FitHistory& history,
                           const DeterminationLimits& limits, const char* units,
                           std::string (*model_of)(const Calibration&), bool units_unequal) {
  const FitHistory::Entry* before = history.earlier(count);
  if (before == nullptr || !fit.b_std) {
    return fmt::format("no fit yet on {:.0f} % of the {} or fewer, to see the rest leave it in place",
                       100 * limits.settle_share, units);
  }
  if (model_of(before->fit) != model_of(fit)) {
    return fmt::format("the model changed between the fits on {} and {} {} ({} before, {} now)", before->samples, count,
                       units, model_of(before->fit), model_of(fit));
  }
  // The nested fits' difference has variance sigma_n^2 - sigma_N^2: (N/n - 1) sigma_N^2 when
  // every unit tells as much (white samples), more when the earlier ones told less (the first
  // poses, before every face was up).
  const double nested = static_cast<double>(count) / static_cast<double>(before->samples) - 1;
  Eigen::Vector3d explained = fit.b_std->array().square() * nested;
  if (units_unequal && before->fit.b_std) {
    explained = explained.cwiseMax(Eigen::Vector3d(before->fit.b_std->array().square() - fit.b_std->array().square()));
  }
  const Eigen::Vector3d ratios =
      (fit.b - before->fit.b).cwiseAbs().cwiseQuotient(explained.cwiseSqrt().cwiseMax(1e-300));
  const double ratio = ratios.maxCoeff();
  if (ratio <= limits.settle_ratio) return {};
  const Eigen::Vector3d move = (fit.b - before->fit.b).cwiseAbs().cwiseQuotient(fit.b_std->cwiseMax(1e-300));
  return fmt::format(
      "the offset still moves: {:.2g} standard errors between the fits on {} and {} {}, {:.2g}x "
      "what the noise explains (at most {:g}x)",
      move.maxCoeff(), before->samples, count, units, ratio, limits.settle_ratio);
}

Determination judge_determination(const Expected<Calibration>& fit, std::size_t samples, const FitHistory& history,
                                  const Coverage& coverage, const DeterminationLimits& limits) {
  Determination d;
  if (!coverage.missing.empty()) d.advice = turn_advice(coverage.missing.front());
  if (!fit) {
    d.lacking.push_back(fit.error());
    return d;
  }
  const MagnetometerQuality* q = fit->magnetometer_quality ? &*fit->magnetometer_quality : nullptr;
  if (q == nullptr || !fit->b_std) {
    d.lacking.push_back(Error{"the fit has no standard errors"});
    return d;
  }
  if (q->coverage < limits.coverage) {
    d.lacking.push_back(Error{
        fmt::format("coverage {:.0f} % of the sphere, below {:.0f} %", 100 * q->coverage, 100 * limits.coverage)});
  }
  if (!(q->heading_error_deg <= limits.heading_error_deg)) {
    d.lacking.push_back(Error{fmt::format("predicted heading error {:.3g} deg, above {:.3g} deg", q->heading_error_deg,
                                          limits.heading_error_deg)});
  }
  if (auto l = settle_lacking(*fit, samples, history, limits, "samples", magnetometer_model, false); !l.empty()) {
    d.lacking.push_back(Error{std::move(l)});
  }
  d.determined = d.lacking.empty();
  return d;
}

}  // namespace triax
