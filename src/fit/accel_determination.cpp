#include "triax/fit/accel_determination.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "triax/static/pose_axes.hpp"

namespace triax {
namespace {

std::string method_of(const Calibration& cal) { return cal.method; }

}  // namespace

double predicted_tilt_error_deg(const Calibration& cal) {
  if (!cal.A_std || !cal.b_std) return std::numeric_limits<double>::infinity();
  const double g = cal.reference;
  const Eigen::Matrix3d A_inv = cal.A.inverse();
  double worst = 0.0;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d raw = g * A_inv.col(k);  // x - b with axis k up
    double across = 0.0;
    for (int i = 0; i < 3; ++i) {
      if (i == k) continue;
      for (int j = 0; j < 3; ++j) {
        across += std::pow((*cal.A_std)(i, j) * raw[j], 2) + std::pow(cal.A(i, j) * (*cal.b_std)[j], 2);
      }
    }
    worst = std::max(worst, std::sqrt(across) / g);
  }
  return worst * 180.0 / M_PI;
}

std::string pose_advice(const std::vector<Eigen::Vector3d>& means) {
  if (means.empty()) return "hold it still, then turn it to another face and hold it still again";
  const AxisAssignment axes = assign_axes(means);
  for (int d = 0; d < 6; ++d) {
    if (axes.count[static_cast<std::size_t>(d)] == 0) {
      return fmt::format("rest it still with {} pointing up", axis_name(d));
    }
  }
  return "rest it still in a new pose, between the faces (on an edge or a corner)";
}

Determination judge_accel_determination(const Expected<CalibrationRun>& run, const std::vector<Eigen::Vector3d>& means,
                                        const FitHistory& history, const DeterminationLimits& limits) {
  Determination d;
  d.advice = pose_advice(means);
  const std::string missing = means.empty() ? std::string("+x, -x, +y, -y, +z, -z") : assign_axes(means).missing();
  if (!missing.empty()) d.lacking.push_back(Error{fmt::format("no still pose with {} pointing up", missing)});
  if (!run) {
    d.lacking.push_back(run.error());
    return d;
  }
  const Calibration& cal = run->calibration;
  if (!cal.A_std || !cal.b_std) {
    d.lacking.push_back(Error{"the fit has no standard errors (too few poses for them)"});
    return d;
  }
  const double tilt = predicted_tilt_error_deg(cal);
  if (!(tilt <= limits.tilt_error_deg)) {
    d.lacking.push_back(
        Error{fmt::format("predicted tilt error {:.3g} deg, above {:.3g} deg", tilt, limits.tilt_error_deg)});
  }
  if (auto l = settle_lacking(cal, means.size(), history, limits, "poses", method_of, true); !l.empty()) {
    d.lacking.push_back(Error{std::move(l)});
  }
  d.determined = d.lacking.empty();
  if (d.determined) d.advice.clear();  // nothing more to hold
  return d;
}

}  // namespace triax
