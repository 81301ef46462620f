#include "calibration_summary.hpp"

#include <fmt/format.h>

#include "cli_common.hpp"

namespace triax::cli {

void print_calibration_summary(const CalibrationRun& run, const std::string& input) {
  const Calibration& c = run.calibration;
  fmt::print(out_stream(), "{} of {}: method {}{}\n", to_string(c.sensor), input, c.method,
             run.method_reason.empty() ? "" : fmt::format(" ({})", run.method_reason));
  if (run.detection) {
    fmt::print(out_stream(), "  {} still interval{} ({} samples); noise level from the {}\n",
               run.detection->intervals.size(), run.detection->intervals.size() == 1 ? "" : "s", c.samples,
               run.detection->noise_source);
  } else {
    fmt::print(out_stream(), "  {} samples\n", c.samples);
  }
  fmt::print(out_stream(), "  A =\n{}", matrix_text(c.A, 4));
  fmt::print(out_stream(), "  b = {}\n", vector_text(c.b));
  if (c.b_std) fmt::print(out_stream(), "  b standard error = {}\n", vector_text(*c.b_std));
  if (c.sensor != Sensor::gyroscope) {
    fmt::print(out_stream(), "  reference |x_hat| = {:.6g}{} {}\n", c.reference,
               c.reference_estimated ? " (estimated)" : "", c.unit);
    fmt::print(out_stream(), "  RMS of 1 - |x_hat|/ref: before {:.5f}, after {:.5f}\n", c.stats.norm_rms_before,
               c.stats.norm_rms_after);
  }
  if (c.stats.axis_rms_after) {
    fmt::print(out_stream(), "  RMS of x_hat - expected per axis: {}\n", vector_text(*c.stats.axis_rms_after));
  }
  if (c.magnetometer_quality) {
    const MagnetometerQuality& q = *c.magnetometer_quality;
    fmt::print(out_stream(), "  model {} ({})\n", to_string(q.model), q.model_reason);
    if (q.model == MagModel::planar) {
      fmt::print(out_stream(), "  coverage {:.0f} % of the turn ({}/36 sectors of 10 deg){}{}\n", 100 * q.coverage,
                 q.covered_cells, q.missing.empty() ? "" : "; none at ", fmt::join(q.missing, ", "));
    } else {
      fmt::print(out_stream(), "  coverage {:.0f} % of the sphere ({}/80 cells){}{}\n", 100 * q.coverage,
                 q.covered_cells, q.missing.empty() ? "" : "; none around ", fmt::join(q.missing, ", "));
    }
    fmt::print(out_stream(),
               "  fitted {} of {} samples ({} thinned in dense regions, {} screened out as outliers); {} "
               "down-weighted by the {} loss\n",
               q.samples_fitted, q.samples_seen, q.thinned, q.screened, q.downweighted, to_string(q.loss));
    fmt::print(out_stream(), "  predicted heading error (worst case, 1 sigma): {:.3g} deg\n", q.heading_error_deg);
    if (q.b_std_white) {
      fmt::print(out_stream(), "  standard errors: {}; white-noise figures b {}, heading error {:.3g} deg\n",
                 q.uncertainty_reason, vector_text(*q.b_std_white), q.heading_error_white_deg);
    }
    if (q.angle_samples > 0) {
      fmt::print(
          out_stream(),
          "  angle between gravity and the field over {} still samples (accelerometer {}): mean {:.2f} deg, spread "
          "{:.2f} deg (li: {:.2f} deg)\n",
          q.angle_samples, q.angle_accelerometer, q.angle_mean_deg, q.angle_spread_deg, q.angle_spread_li_deg);
    }
  }
  for (const auto& w : c.warnings) warn(w);
}

}  // namespace triax::cli
