#include "mag_flags.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <optional>

#include "triax/geo/wmm.hpp"

namespace triax::cli {

// The WMM field strength in `unit`, and a line saying where it came from.
Expected<std::pair<double, std::string>> field_from_wmm(const std::vector<std::string>& args, const std::string& unit) {
  double number[3];
  const char* names[3] = {"LAT", "LON", "ALT"};
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    number[k] = std::strtod(args[static_cast<std::size_t>(k)].c_str(), &end);
    if (end == args[static_cast<std::size_t>(k)].c_str() || *end != '\0' || !std::isfinite(number[k])) {
      return Error{
          fmt::format("--field-from-wmm {}: \"{}\" is not a number", names[k], args[static_cast<std::size_t>(k)])};
    }
  }
  auto year = geo::decimal_year(args[3]);
  if (!year) return year.error().prefixed("--field-from-wmm DATE: ");
  auto field = geo::wmm_field(number[0], number[1], number[2] / 1000, *year);
  if (!field) return field.error().prefixed("--field-from-wmm: ");
  const MagBounds probe = default_mag_bounds(unit);
  if (!(probe.field_max > 0)) {
    return Error{
        fmt::format("--field-from-wmm: the unit \"{}\" is not one triax can convert to (uT, nT, mT, T, G, mG)", unit)};
  }
  // The bounds are 15..95 uT in that unit: their ratio gives the unit's size.
  const double per_uT = probe.field_max / 95.0;
  const double value = field->total_nT / 1000 * per_uT;
  return std::make_pair(value, fmt::format("WMM-2025 at {} deg, {} deg, {} m on {}: F = {:.5g} {}, inclination "
                                           "{:.2f} deg, declination {:.2f} deg",
                                           number[0], number[1], number[2], args[3], value, unit,
                                           field->inclination_deg, field->declination_deg));
}

Expected<FieldChoice> choose_field(double field, const std::string& field_unit, const std::vector<std::string>& wmm) {
  if (field < 0 || !std::isfinite(field)) return Error{fmt::format("--field {}: expected a value > 0", field)};
  FieldChoice c{field, field_unit, ""};
  if (!wmm.empty()) {
    if (field > 0) return Error{"--field and --field-from-wmm: give one of them"};
    auto strength = field_from_wmm(wmm, field_unit.empty() ? "uT" : field_unit);
    if (!strength) return strength.error();
    c.strength = strength->first;
    if (c.unit.empty()) c.unit = "uT";
    c.source = strength->second;
  }
  if (c.unit.empty()) c.unit = c.strength > 0 ? "units of --field" : "input units";
  return c;
}

void add_mag_flags(CLI::App* app, MagFlags& m) {
  const std::string group = "Magnetometer (auto and ml)";
  app->add_option("--model", m.model,
                  "hard (offset only), diagonal, full, auto (the simplest the data supports), or planar (turns about "
                  "the vertical only: the horizontal field)")
      ->capture_default_str()
      ->group(group);
  app->add_option("--loss", m.loss, "Robust loss: none, huber or cauchy")->capture_default_str()->group(group);
  app->add_option("--loss-scale", m.loss_scale, "Loss scale in raw units (default: 3 robust sigmas of the noise)")
      ->group(group);
  app->add_option("--per-cell", m.per_cell, "Samples kept per direction cell (of 80) when thinning dense regions")
      ->capture_default_str()
      ->group(group);
  app->add_option("--coverage-warning", m.coverage_warning, "Warn when less of the sphere than this share is covered")
      ->capture_default_str()
      ->group(group);
  app->add_flag("--no-bounds", m.no_bounds,
                "Do not check the sanity bounds (by default a fit beyond them is kept with a "
                "warning)")
      ->group(group);
  app->add_flag("--strict-bounds", m.strict_bounds,
                "Refuse a fit beyond the sanity bounds, as ArduPilot's compass calibrator does")
      ->group(group);
  app->add_option("--field-range", m.field_range, "MIN,MAX expected fitted field (default 15-95 uT if --field-unit)")
      ->delimiter(',')
      ->expected(2)
      ->group(group);
  app->add_option("--max-offset", m.max_offset, "Largest expected offset, in multiples of the field")
      ->capture_default_str()
      ->group(group);
  app->add_option("--max-axis-ratio", m.max_axis_ratio, "Largest expected ratio of the axes' scales")
      ->capture_default_str()
      ->group(group);
  app->add_flag("--progress", m.progress, "Show reading and coverage progress even when stderr is not a terminal")
      ->group(group);
}

Expected<MagCalibratorOptions> mag_options(const MagFlags& m, const FitOptions& fit) {
  MagCalibratorOptions o;
  o.fit = fit;
  if (!set_mag_model(o, m.model)) {
    return Error{fmt::format("--model {}: expected hard, diagonal, full, planar or auto", m.model)};
  }
  const auto loss = robust_loss_from_string(m.loss);
  if (!loss) return Error{fmt::format("--loss {}: expected none, huber or cauchy", m.loss)};
  o.loss = *loss;
  if (m.loss_scale < 0 || !std::isfinite(m.loss_scale)) {
    return Error{fmt::format("--loss-scale {}: expected a value > 0", m.loss_scale)};
  }
  o.loss_scale = m.loss_scale;
  if (m.per_cell < 1) return Error{"--per-cell: expected at least 1"};
  o.per_cell = m.per_cell;
  if (!(m.coverage_warning >= 0 && m.coverage_warning <= 1)) {
    return Error{fmt::format("--coverage-warning {}: expected a share between 0 and 1", m.coverage_warning)};
  }
  o.coverage_warning = m.coverage_warning;
  o.bounds = default_mag_bounds(fit.unit);
  o.bounds.enabled = !m.no_bounds;
  o.bounds.strict = m.strict_bounds;
  if (m.no_bounds && m.strict_bounds) return Error{"--no-bounds and --strict-bounds: choose one"};
  if (!m.field_range.empty()) {
    if (!(m.field_range[0] > 0 && m.field_range[1] > m.field_range[0])) {
      return Error{fmt::format("--field-range {},{}: expected 0 < MIN < MAX", m.field_range[0], m.field_range[1])};
    }
    o.bounds.field_min = m.field_range[0];
    o.bounds.field_max = m.field_range[1];
  }
  if (!(m.max_offset > 0)) return Error{fmt::format("--max-offset {}: expected a value > 0", m.max_offset)};
  if (!(m.max_axis_ratio >= 1))
    return Error{fmt::format("--max-axis-ratio {}: expected a value >= 1", m.max_axis_ratio)};
  o.bounds.max_offset_ratio = m.max_offset;
  o.bounds.max_axis_ratio = m.max_axis_ratio;
  return o;
}

Expected<CalibrationRun> mag_calibration_run(Expected<Calibration> finished, const std::string& input,
                                             const FitOptions& fit) {
  if (!finished) return finished.error().prefixed(input + ": ");
  finished->reference_estimated = !(fit.reference > 0);
  if (auto finite = check_finite(*finished); !finite) return finite.error();
  CalibrationRun run;
  run.calibration = std::move(*finished);
  run.method_reason = run.calibration.method == "planar"
                          ? "the ellipse of a turn about one axis, fitted geometrically: the horizontal field"
                          : "li refined geometrically, with coverage, model choice and bounds";
  return run;
}

}  // namespace triax::cli
