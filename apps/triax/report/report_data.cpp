#include "report_data.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "../cli_words.hpp"
#include "triax/compare/compare_methods.hpp"
#include "triax/core/version.hpp"
#include "triax/fit/accel_norm.hpp"
#include "triax/fit/mag_planar.hpp"
#include "triax/noise/allan_curve.hpp"
#include "triax/noise/noise_fit.hpp"
#include "triax/quality/coverage.hpp"
#include "triax/quality/evaluate.hpp"

namespace triax::cli {
namespace {

using nlohmann::json;

json matrix(const Eigen::Matrix3d& m) {
  return json::array({{m(0, 0), m(0, 1), m(0, 2)}, {m(1, 0), m(1, 1), m(1, 2)}, {m(2, 0), m(2, 1), m(2, 2)}});
}

// A number for display only: 5 significant digits keep the file small (the tables use
// the full values).
double shown(double v) {
  if (!std::isfinite(v) || v == 0) return v;
  const double scale = std::pow(10.0, 4 - std::floor(std::log10(std::abs(v))));
  const double rounded = std::round(v * scale) / scale;
  // Below about 1e-304 the scale overflows, near the largest double the rounding does.
  return std::isfinite(rounded) ? rounded : v;
}

// Every `step`-th column, at most `max` of them.
std::vector<Eigen::Index> display_columns(Eigen::Index n, std::size_t max) {
  const Eigen::Index step =
      std::max<Eigen::Index>(1, (n + static_cast<Eigen::Index>(max) - 1) / static_cast<Eigen::Index>(max));
  std::vector<Eigen::Index> cols;
  for (Eigen::Index i = 0; i < n; i += step) cols.push_back(i);
  return cols;
}

// Decimation for time series that keeps the extremes: the samples are cut into equal
// buckets and each keeps, per axis, its smallest and largest sample (in time order), so a
// spike or a saturated sample never disappears from the plot. At most `max` columns.
std::vector<Eigen::Index> envelope_columns(const Eigen::Matrix3Xd& x, std::size_t max) {
  const Eigen::Index n = x.cols();
  std::vector<Eigen::Index> cols;
  if (n <= static_cast<Eigen::Index>(max)) {
    for (Eigen::Index i = 0; i < n; ++i) cols.push_back(i);
    return cols;
  }
  const Eigen::Index buckets = static_cast<Eigen::Index>(max) / 6;
  for (Eigen::Index k = 0; k < buckets; ++k) {
    const Eigen::Index begin = k * n / buckets, size = (k + 1) * n / buckets - begin;
    std::vector<Eigen::Index> picks;
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Index lowest = 0, highest = 0;
      x.row(axis).segment(begin, size).minCoeff(&lowest);
      x.row(axis).segment(begin, size).maxCoeff(&highest);
      picks.push_back(begin + lowest);
      picks.push_back(begin + highest);
    }
    std::sort(picks.begin(), picks.end());
    picks.erase(std::unique(picks.begin(), picks.end()), picks.end());
    cols.insert(cols.end(), picks.begin(), picks.end());
  }
  return cols;
}

json rows_of(const Eigen::Matrix3Xd& x, const std::vector<Eigen::Index>& cols) {
  json out = json::array();
  for (int k = 0; k < 3; ++k) {
    json row = json::array();
    for (Eigen::Index i : cols) row.push_back(shown(x(k, i)));
    out.push_back(row);
  }
  return out;
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return text;
}

// pass / warn / fail and why, from the fit and its figures.
json summary_of(Sensor s, const Calibration* cal, const std::string& failure) {
  json j{{"sensor", std::string(to_string(s))}};
  json reasons = json::array();
  if (!cal) {
    j["status"] = "fail";
    reasons.push_back(failure.empty() ? "not calibrated" : failure);
    j["reasons"] = reasons;
    return j;
  }
  std::string status = "pass";
  reasons.push_back(fmt::format("method {}", cal->method));
  if (s != Sensor::gyroscope) {
    reasons.push_back(fmt::format("RMS of 1 - |x_hat|/ref: {:.5f} before, {:.5f} after", cal->stats.norm_rms_before,
                                  cal->stats.norm_rms_after));
    // A residual above 1 % of the reference is more than any of the methods leave on a
    // sound recording: something the model does not hold.
    if (cal->stats.norm_rms_after > 0.01) {
      status = "warn";
      reasons.push_back("the residual is above 1 % of the reference");
    }
  }
  const auto option = [&](const char* key) {
    const auto it = cal->options.find(key);
    return it == cal->options.end() ? std::string() : it->second;
  };
  if (s == Sensor::gyroscope && cal->stats.turn_misfit) {
    const std::string known = option("known_turns");
    reasons.push_back(fmt::format("RMS gravity-direction misfit over {} turns: {:.3g} rad{}", cal->intervals,
                                  cal->stats.turn_misfit->after_rad,
                                  known.empty() ? "" : fmt::format("; and {} revolutions of a known angle", known)));
  }
  if (s == Sensor::gyroscope && cal->method == "known-turns") {
    reasons.push_back(fmt::format("the full A from {} turns of {} deg about the vertical (Ferraris' protocol)",
                                  option("turns"), option("turn_angle_deg")));
  }
  if (cal->magnetometer_quality) {
    const auto& q = *cal->magnetometer_quality;
    reasons.push_back(fmt::format("model {}, coverage {:.0f} %, predicted heading error {:.3g} deg", to_string(q.model),
                                  100 * q.coverage, q.heading_error_deg));
    if (q.b_std_white) {
      reasons.push_back(
          fmt::format("standard errors: {} (white-noise figure: heading error {:.3g} deg, offset errors "
                      "{:.2f}x smaller)",
                      q.uncertainty_reason, q.heading_error_white_deg, q.uncertainty_ratio));
    }
    if (q.angle_samples > 0) {
      reasons.push_back(fmt::format(
          "angle between gravity and the field over {} still samples: spread {:.2f} deg (li on the same samples: "
          "{:.2f} deg), mean {:.2f} deg",
          q.angle_samples, q.angle_spread_deg, q.angle_spread_li_deg, q.angle_mean_deg));
    }
  }
  for (const auto& w : cal->warnings) {
    status = "warn";
    reasons.push_back(w);
  }
  j["status"] = status;
  j["reasons"] = reasons;
  return j;
}

json coverage_json(const Eigen::Matrix3Xd& x, const Calibration& cal) {
  const Coverage c = coverage(x, cal);
  const auto& grid = model::SphereGrid::instance();
  const auto az_el = [](const Eigen::Vector3d& d) {
    return json::array({std::atan2(d.y(), d.x()) * 180 / M_PI, std::asin(std::clamp(d.z(), -1.0, 1.0)) * 180 / M_PI});
  };
  json cells = json::array();
  for (int k = 0; k < model::SphereGrid::kCells; ++k) {
    const json centre = az_el(grid.centre(k));
    json corners = json::array();
    for (const auto& v : grid.corners(k)) corners.push_back(az_el(v));
    cells.push_back(
        {{"az", centre[0]}, {"el", centre[1]}, {"corners", corners}, {"count", c.counts[static_cast<std::size_t>(k)]}});
  }
  return {{"cells", cells}, {"share", c.share}, {"describe", c.describe()}};
}

// A turn about one axis (the planar model): samples per sector of calibrated heading, as
// the fit counts them.
json turn_coverage_json(const Eigen::Matrix3Xd& x, const Calibration& cal) {
  std::vector<std::size_t> counts(kHeadingSectors, 0);
  for (Eigen::Index i = 0; i < x.cols(); ++i) ++counts[static_cast<std::size_t>(heading_sector(cal.apply(x.col(i))))];
  json heading = json::array();
  const double width = 360.0 / kHeadingSectors;
  for (int k = 0; k < kHeadingSectors; ++k) heading.push_back(width * (k + 0.5));
  const auto covered = std::count_if(counts.begin(), counts.end(), [](std::size_t n) { return n > 0; });
  return {{"heading", heading},
          {"counts", counts},
          {"describe", fmt::format("{} of {} sectors hold samples", covered, kHeadingSectors)}};
}

// The paper's comparison: each method's per-sample norm error and its RMS row.
void add_comparison(json& sensor, const io::Recording& rec, Sensor s, const Eigen::Matrix3Xd& samples,
                    const std::vector<Eigen::Index>& cols, const StaticOptions& still) {
  CalibrateOptions co;
  co.still = still;
  auto cmp = compare_methods(rec, s, co);
  if (!cmp) {
    sensor["comparison_failure"] = cli_words(cmp.error());
    return;
  }
  json index = json::array();
  for (Eigen::Index i : cols) index.push_back(i);
  json methods = json::object();
  json rows = json::array();
  for (const MethodOutcome& o : cmp->outcomes) {
    const std::string label = o.method + (o.centered ? "" : " (no mean removal)");
    json row = {label, o.calibration ? fmt::format("{:.6f}", o.figures.norm_rms) : "failed: " + cli_words(o.failure)};
    if (cmp->six_position) row.push_back(o.figures.overall_rms ? fmt::format("{:.6f}", *o.figures.overall_rms) : "-");
    rows.push_back(row);
    if (!o.calibration || o.method == "none") continue;
    json r = json::array();
    for (Eigen::Index i : cols) r.push_back(shown(1 - o.calibration->apply(samples.col(i)).norm() / cmp->reference));
    methods[label] = r;
  }
  json columns = {"method", "RMS of 1 - |x_hat|/ref"};
  if (cmp->six_position) columns.push_back("RMS of x_hat - expected (overall)");
  sensor["rms_table"] = {{"columns", columns}, {"rows", rows}};
  sensor["norm_error"] = {{"index", index}, {"methods", methods}};
}

// The Allan deviation of the gyroscope over the longest still interval, when it lasts
// 20 s or more, with the fitted noise terms.
std::optional<json> allan_json(const io::Recording& rec, const StaticDetection& det) {
  if (!rec.has(Sensor::gyroscope) || det.intervals.empty()) return std::nullopt;
  const auto longest =
      *std::max_element(det.intervals.begin(), det.intervals.end(),
                        [](const StaticInterval& a, const StaticInterval& b) { return a.size() < b.size(); });
  const double seconds = rec.time_s(longest.end - 1) - rec.time_s(longest.begin);
  if (seconds < 20) return std::nullopt;
  io::Recording part;
  part.path = rec.path;
  part.rate_hz = rec.rate_hz;
  const auto n = static_cast<Eigen::Index>(longest.size());
  part.sensors[Sensor::gyroscope] = rec[Sensor::gyroscope].middleCols(static_cast<Eigen::Index>(longest.begin), n);
  auto curve = allan_of_recording(part, Sensor::gyroscope, {});
  if (!curve || curve->tau.size() < 3) return std::nullopt;
  json adev, model;
  json notes = json::array();
  for (std::size_t k = 0; k < 3; ++k) {
    const NoiseFit fit = fit_noise(curve->tau, curve->adev[k], curve->m, curve->samples);
    const char axis = "xyz"[k];
    if (fit.filtered_points > 0) {
      notes.push_back(fmt::format("{}: the sensor's filter bends the curve up to tau {:.3g} s; left out of the fit",
                                  axis, fit.filtered_to_s));
    }
    for (const UnexplainedRange& r : fit.goodness.unexplained) {
      notes.push_back(fmt::format("{}: the model does not explain tau {:.3g}-{:.3g} s (the curve lies {} it)", axis,
                                  r.tau_from, r.tau_to, r.above ? "above" : "below"));
    }
    if (const auto& line = fit.conventional.white_noise) {
      notes.push_back(fmt::format("{}: white noise {:.4g} (fit), {:.4g} (the -1/2 line at 1 s)", axis,
                                  fit.parameters[static_cast<std::size_t>(NoiseTerm::random_walk)].value, *line));
    }
    json values = json::array();
    for (double tau : curve->tau) values.push_back(std::sqrt(std::max(0.0, fit.variance(tau))));
    adev[std::string(1, "xyz"[k])] = curve->adev[k];
    model[std::string(1, "xyz"[k])] = values;
  }
  return json{{"sensor", "gyroscope"},
              {"unit", "raw units"},
              {"source", fmt::format("still {:.1f}-{:.1f} s", rec.time_s(longest.begin), rec.time_s(longest.end - 1))},
              {"tau", curve->tau},
              {"adev", adev},
              {"model", model},
              {"notes", notes}};
}

// The still intervals an IMU calibration used, from its summary's times: the initial
// rest and the poses it found at its own threshold.
std::vector<StaticInterval> intervals_of(const io::Recording& rec, const io::ImuSummary& imu) {
  // The first sample at or after `seconds` (the summary's times are the samples' own).
  const auto index_at = [&](double seconds) {
    std::size_t lo = 0, hi = rec.size();
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (rec.time_s(mid) < seconds - 1e-6) {
        lo = mid + 1;
      } else {
        hi = mid;
      }
    }
    return lo;
  };
  std::vector<StaticInterval> out;
  const auto add = [&](double from, double to) {
    StaticInterval iv;
    iv.begin = index_at(from);
    iv.end = std::min(rec.size(), index_at(to) + 1);
    if (iv.end > iv.begin) out.push_back(iv);
  };
  add(imu.initial_start_s, imu.initial_end_s);
  for (const auto& [from, to] : imu.poses_s) add(from, to);
  return out;
}

}  // namespace

// Bias against temperature: one-minute means of the still samples, less the constant c0, and
// the fit's change from T_ref with its two-sigma band, at the means' temperatures (sorted: the
// plot's x). The still intervals are those the page shows.
json thermal_json(const io::Recording& rec, const ThermalCalibration& t, const std::vector<StaticInterval>& still) {
  const Eigen::Matrix3Xd& x = rec[t.sensor];
  const auto minute = static_cast<std::size_t>(std::max(1.0, std::round(60.0 * (rec.rate_hz > 0 ? rec.rate_hz : 1))));
  std::vector<std::pair<double, Eigen::Vector3d>> means;
  for (const auto& iv : still) {
    for (std::size_t begin = iv.begin; begin + minute <= iv.end; begin += minute) {
      double T = 0;
      std::size_t n = 0;
      for (std::size_t i = begin; i < begin + minute; ++i) {
        if (std::isfinite(rec.temperature[i])) {
          T += rec.temperature[i];
          ++n;
        }
      }
      if (n == 0) continue;
      const Eigen::Vector3d m =
          x.middleCols(static_cast<Eigen::Index>(begin), static_cast<Eigen::Index>(minute)).rowwise().mean();
      means.emplace_back(T / static_cast<double>(n), m - t.bias(t.T_ref));
    }
  }
  std::sort(means.begin(), means.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  json T = json::array();
  std::array<json, 3> points, fit, lo, hi;
  for (auto& a : {&points, &fit, &lo, &hi}) a->fill(json::array());
  for (const auto& [temperature, m] : means) {
    T.push_back(shown(temperature));
    const Eigen::Vector3d change = t.bias_change(temperature);
    const Eigen::Vector3d sd = t.bias_change_std(temperature);
    for (std::size_t a = 0; a < 3; ++a) {
      const auto k = static_cast<Eigen::Index>(a);
      points[a].push_back(shown(m[k]));
      fit[a].push_back(shown(change[k]));
      lo[a].push_back(shown(change[k] - 2 * sd[k]));
      hi[a].push_back(shown(change[k] + 2 * sd[k]));
    }
  }
  json axes = json::object();
  for (std::size_t a = 0; a < 3; ++a) {
    axes[std::string(1, "xyz"[a])] = {{"points", points[a]}, {"fit", fit[a]}, {"lo", lo[a]}, {"hi", hi[a]}};
  }
  return {{"T", T},           {"axes", axes},     {"unit", t.unit.empty() ? "input units" : t.unit},
          {"T_ref", t.T_ref}, {"order", t.order}, {"order_reason", t.order_reason}};
}

json report_data(const ReportInput& in) {
  const io::Recording& rec = *in.recording;
  json j;
  j["version"] = kVersion;
  j["command"] = in.command;
  j["created"] = utc_now();
  j["input"] = rec.path;
  j["samples"] = rec.size();
  j["rate_hz"] = rec.rate_hz;

  // The recording holding a sensor: the magnetometer may have been recorded apart.
  const auto source = [&](Sensor s) -> const io::Recording& {
    return s == Sensor::magnetometer && in.magnetometer ? *in.magnetometer : rec;
  };
  std::optional<StaticDetection> detection;
  if (rec.has(Sensor::accelerometer) || rec.has(Sensor::gyroscope)) {
    if (auto d = detect_static(rec, in.still)) detection = std::move(*d);
  }
  // With an IMU calibration the intervals shown are those it used, not a fresh detection's.
  if (in.calibrations.imu) {
    if (!detection) detection.emplace();
    detection->intervals = intervals_of(rec, *in.calibrations.imu);
  }
  json summary = json::array();
  json sensors = json::object();
  for (Sensor s : kAllSensors) {
    if (!source(s).has(s)) continue;
    const Eigen::Matrix3Xd& x = source(s)[s];
    const auto& cal = in.calibrations[s];
    summary.push_back(summary_of(s, cal ? &*cal : nullptr, in.failures[s]));
    if (!cal) {
      // No calibration: the raw cloud still shows what went wrong.
      if (s != Sensor::gyroscope) {
        const auto cols = display_columns(x.cols(), in.max_points);
        const Eigen::Vector3d mean = x.rowwise().mean();
        sensors[std::string(to_string(s))] = {
            {"cloud", {{"raw", rows_of(x, cols)}, {"raw_centre", {mean[0], mean[1], mean[2]}}, {"raw_unit", "raw"}}}};
      }
      continue;
    }
    json sensor;
    sensor["calibration"] = {{"A", matrix(cal->A)},
                             {"b", {cal->b[0], cal->b[1], cal->b[2]}},
                             {"method", cal->method},
                             {"reference", cal->reference},
                             {"unit", cal->unit}};
    if (cal->A_std) sensor["calibration"]["A_std"] = matrix(*cal->A_std);
    if (cal->b_std) sensor["calibration"]["b_std"] = {(*cal->b_std)[0], (*cal->b_std)[1], (*cal->b_std)[2]};
    if (s != Sensor::gyroscope) {
      // The accelerometer's fit sees its still samples, the magnetometer's every sample.
      const Eigen::Matrix3Xd samples =
          s == Sensor::accelerometer && detection ? still_samples(x, detection->intervals) : Eigen::Matrix3Xd(x);
      const auto cols = display_columns(samples.cols(), in.max_points);
      const Eigen::Matrix3Xd calibrated = cal->A * (samples.colwise() - cal->b);
      const Eigen::Vector3d mean = samples.rowwise().mean();
      sensor["cloud"] = {{"raw", rows_of(samples, cols)},
                         {"raw_centre", {mean[0], mean[1], mean[2]}},
                         {"raw_unit", "raw"},
                         {"calibrated", rows_of(calibrated, cols)},
                         {"unit", cal->unit},
                         {"reference", cal->reference}};
      // Each method's errors are one series: fewer points each.
      add_comparison(sensor, source(s), s, samples, display_columns(samples.cols(), in.max_points / 4), in.still);
      if (s == Sensor::magnetometer) {
        if (cal->method == "planar") {
          sensor["turn_coverage"] = turn_coverage_json(samples, *cal);
        } else {
          sensor["coverage"] = coverage_json(samples, *cal);
        }
      }
    }
    sensors[std::string(to_string(s))] = sensor;
  }
  j["summary"] = summary;
  j["sensors"] = sensors;
  // The thermal calibrations, where the recording has the temperatures to show them against.
  json thermal = json::object();
  for (Sensor s : kAllSensors) {
    const auto& t = in.calibrations.thermal[s];
    const io::Recording& r = source(s);
    if (!t || !r.has(s) || r.temperature.size() != r.size()) continue;
    std::vector<StaticInterval> still = detection && &r == &rec ? detection->intervals : std::vector<StaticInterval>{};
    if (still.empty()) still.push_back({0, r.size(), {}});
    thermal[std::string(to_string(s))] = thermal_json(r, *t, still);
  }
  if (!thermal.empty()) j["thermal"] = thermal;
  if (const auto& imu = in.calibrations.imu) {
    json sweep = json::array();
    for (const auto& t : imu->sweep) sweep.push_back({t.factor, t.poses, t.residual});
    j["imu"] = {{"initial", {imu->initial_start_s, imu->initial_end_s}},
                {"initial_source", initial_source_words(imu->initial_source)},
                {"threshold_factor", imu->threshold_factor},
                {"sweep", sweep},
                {"poses", imu->poses_s.size()},
                {"warnings", imu->warnings}};
    if (imu->dip_deg) j["imu"]["dip_deg"] = *imu->dip_deg;
    if (imu->dip_std_deg) j["imu"]["dip_std_deg"] = *imu->dip_std_deg;
  }

  // Every sensor's time series, with the still intervals.
  // Without timestamps or a rate the samples are simply counted.
  const bool timed = !rec.t_ns.empty() || rec.rate_hz > 0;
  json still = json::array();
  if (detection && timed) {
    for (const auto& iv : detection->intervals) still.push_back({rec.time_s(iv.begin), rec.time_s(iv.end - 1)});
  }
  json series_of_sensors = json::object();
  for (Sensor s : kAllSensors) {
    const io::Recording& r = source(s);
    if (!r.has(s)) continue;
    // On the main recording's clock (a magnetometer recorded apart starts at its own time).
    const double shift = &r != &rec && !r.t_ns.empty() && !rec.t_ns.empty()
                             ? static_cast<double>(r.t_ns.front() - rec.t_ns.front()) * 1e-9
                             : 0.0;
    json t = json::array();
    const auto cols = envelope_columns(r[s], in.max_points);
    for (Eigen::Index i : cols) {
      t.push_back(timed ? std::round((r.time_s(static_cast<std::size_t>(i)) + shift) * 1000) / 1000
                        : static_cast<double>(i));
    }
    const json rows = rows_of(r[s], cols);
    const char p = column_prefix(s);
    series_of_sensors[std::string(to_string(s))] = {
        {"t", t},
        {"unit", fmt::format("{} (raw)", to_string(s))},
        {"series",
         {{fmt::format("{}x", p), rows[0]}, {fmt::format("{}y", p), rows[1]}, {fmt::format("{}z", p), rows[2]}}}};
  }
  if (!series_of_sensors.empty()) {
    j["timeseries"] = {{"x_label", timed ? "time (s)" : "sample"}, {"still", still}, {"sensors", series_of_sensors}};
  }
  if (detection) {
    if (auto a = allan_json(rec, *detection)) j["allan"] = *a;
  }
  return j;
}

}  // namespace triax::cli
