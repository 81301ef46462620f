#include "triax/io/calibration_json.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <type_traits>

#include "triax/core/version.hpp"
#include "triax/io/atomic_file.hpp"

namespace triax::io {
namespace {

using nlohmann::json;

json matrix_json(const Eigen::Matrix3d& m) {
  json rows = json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2)});
  return rows;
}

json vector_json(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

// The optional fields, read with their types checked: the first one of the wrong type (a
// string for a number, a null) is kept as the error, naming its place, and the default used
// meanwhile, so the reader goes on to the end and then refuses the file.
class TypedFields {
 public:
  explicit TypedFields(const std::string& path) : path_(path) {}

  template <class T>
  T get(const json& j, const std::string& where, const char* key, T fallback) {
    if (!j.is_object() || !j.contains(key)) return fallback;
    const json& v = j[key];
    const char* expected = nullptr;
    if constexpr (std::is_same_v<T, std::string>) {
      if (v.is_string()) return v.get<std::string>();
      expected = "a string";
    } else if constexpr (std::is_same_v<T, bool>) {
      if (v.is_boolean()) return v.get<bool>();
      expected = "true or false";
    } else if constexpr (std::is_integral_v<T>) {
      if (v.is_number_integer() && v.get<long long>() >= 0 &&
          static_cast<unsigned long long>(v.get<long long>()) <= std::numeric_limits<T>::max()) {
        return static_cast<T>(v.get<long long>());
      }
      if (v.is_number_unsigned() && v.get<unsigned long long>() <= std::numeric_limits<T>::max()) {
        return static_cast<T>(v.get<unsigned long long>());
      }
      expected = "a whole number >= 0";
    } else {
      if (v.is_number() && std::isfinite(v.get<double>())) return v.get<double>();
      expected = "a finite number";
    }
    if (!error_) {
      std::string found = v.dump();
      if (found.size() > 40) found = found.substr(0, 37) + "...";
      error_ = Error{fmt::format("{}: {}{}{}: found {}, expected {}", path_, where, where.empty() ? "" : ".", key,
                                 found, expected)};
    }
    return fallback;
  }

  // A name among `choices`, read back into its enum by `parse`.
  template <class E, class Parse>
  E get_choice(const json& j, const std::string& where, const char* key, E fallback, Parse parse, const char* choices) {
    const std::string name = get(j, where, key, std::string(to_string(fallback)));
    if (const auto value = parse(name)) return *value;
    if (!error_) {
      error_ = Error{fmt::format("{}: {}{}{}: found \"{}\", expected {}", path_, where, where.empty() ? "" : ".", key,
                                 name, choices)};
    }
    return fallback;
  }

  const std::optional<Error>& error() const { return error_; }

 private:
  std::string path_;
  std::optional<Error> error_;
};

// j[key] as a vector of 3 finite numbers, or nothing.
std::optional<Eigen::Vector3d> vector_from_json(const json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3) return std::nullopt;
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    const json& e = j[key][static_cast<std::size_t>(k)];
    if (!e.is_number() || !std::isfinite(e.get<double>())) return std::nullopt;
    v[k] = e.get<double>();
  }
  return v;
}

// j[key] as 3 rows of 3 finite numbers, or nothing.
std::optional<Eigen::Matrix3d> matrix_from_json(const json& j, const char* key) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 3) return std::nullopt;
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    const json row = {{"row", j[key][static_cast<std::size_t>(r)]}};
    const auto v = vector_from_json(row, "row");
    if (!v) return std::nullopt;
    m.row(r) = v->transpose();
  }
  return m;
}

json quality_json(const MagnetometerQuality& q) {
  json j = {{"model", to_string(q.model)},
            {"model_reason", q.model_reason},
            {"loss", to_string(q.loss)},
            {"loss_scale", q.loss_scale},
            {"downweighted", q.downweighted},
            {"samples_seen", q.samples_seen},
            {"thinned", q.thinned},
            {"screened", q.screened},
            {"samples_fitted", q.samples_fitted},
            {"residual_sigma", q.residual_sigma},
            {"coverage", q.coverage},
            {"covered_cells", q.covered_cells},
            {"missing_regions", q.missing},
            {"heading_error_deg", q.heading_error_deg},
            {"heading_error_white_deg", q.heading_error_white_deg},
            {"jackknife_blocks", q.jackknife_blocks},
            {"uncertainty_ratio", q.uncertainty_ratio},
            {"residual_correlation_samples", q.residual_correlation},
            {"model_error_ratio", q.model_error_ratio},
            {"uncertainty_reason", q.uncertainty_reason}};
  if (q.angle_samples > 0) {
    j["gravity_field_angle"] = {{"samples", q.angle_samples},
                                {"mean_deg", q.angle_mean_deg},
                                {"spread_deg", q.angle_spread_deg},
                                {"spread_li_deg", q.angle_spread_li_deg},
                                {"accelerometer", q.angle_accelerometer}};
  }
  if (q.A_std_white) j["A_std_white"] = matrix_json(*q.A_std_white);
  if (q.b_std_white) j["b_std_white"] = vector_json(*q.b_std_white);
  return j;
}

MagnetometerQuality quality_from_json(const json& j, const std::string& where, TypedFields& typed) {
  MagnetometerQuality q;
  q.model = typed.get_choice(j, where, "model", q.model, mag_model_from_string, "hard, diagonal, full or planar");
  q.model_reason = typed.get(j, where, "model_reason", std::string());
  q.loss = typed.get_choice(j, where, "loss", q.loss, robust_loss_from_string, "none, huber or cauchy");
  q.loss_scale = typed.get(j, where, "loss_scale", 0.0);
  q.downweighted = typed.get(j, where, "downweighted", std::size_t{0});
  q.samples_seen = typed.get(j, where, "samples_seen", std::size_t{0});
  q.thinned = typed.get(j, where, "thinned", std::size_t{0});
  q.screened = typed.get(j, where, "screened", std::size_t{0});
  q.samples_fitted = typed.get(j, where, "samples_fitted", std::size_t{0});
  q.residual_sigma = typed.get(j, where, "residual_sigma", 0.0);
  q.coverage = typed.get(j, where, "coverage", 0.0);
  q.covered_cells = typed.get(j, where, "covered_cells", 0);
  if (j.contains("missing_regions") && j["missing_regions"].is_array()) {
    for (const auto& m : j["missing_regions"]) {
      if (m.is_string()) q.missing.push_back(m.get<std::string>());
    }
  }
  q.heading_error_deg = typed.get(j, where, "heading_error_deg", 0.0);
  q.heading_error_white_deg = typed.get(j, where, "heading_error_white_deg", 0.0);
  q.jackknife_blocks = typed.get(j, where, "jackknife_blocks", 0);
  q.uncertainty_ratio = typed.get(j, where, "uncertainty_ratio", 1.0);
  q.residual_correlation = typed.get(j, where, "residual_correlation_samples", 0.0);
  q.model_error_ratio = typed.get(j, where, "model_error_ratio", 0.0);
  q.uncertainty_reason = typed.get(j, where, "uncertainty_reason", std::string());
  if (j.contains("gravity_field_angle") && j["gravity_field_angle"].is_object()) {
    const json& a = j["gravity_field_angle"];
    q.angle_samples = typed.get(a, where + ".gravity_field_angle", "samples", std::size_t{0});
    q.angle_mean_deg = typed.get(a, where + ".gravity_field_angle", "mean_deg", 0.0);
    q.angle_spread_deg = typed.get(a, where + ".gravity_field_angle", "spread_deg", 0.0);
    q.angle_spread_li_deg = typed.get(a, where + ".gravity_field_angle", "spread_li_deg", 0.0);
    q.angle_accelerometer = typed.get(a, where + ".gravity_field_angle", "accelerometer", std::string());
  }
  if (auto m = matrix_from_json(j, "A_std_white")) q.A_std_white = *m;
  if (auto v = vector_from_json(j, "b_std_white")) q.b_std_white = *v;
  return q;
}

json imu_json(const ImuSummary& s) {
  json j;
  j["initial_still"] = {{"start_s", s.initial_start_s}, {"end_s", s.initial_end_s}, {"source", s.initial_source}};
  j["threshold_factor"] = s.threshold_factor;
  json sweep = json::array();
  for (const auto& t : s.sweep) sweep.push_back({{"factor", t.factor}, {"poses", t.poses}, {"residual", t.residual}});
  j["threshold_sweep"] = sweep;
  json poses = json::array();
  for (const auto& [a, b] : s.poses_s) poses.push_back({a, b});
  j["poses_s"] = poses;
  if (s.dip_deg) j["dip_deg"] = *s.dip_deg;
  if (s.dip_std_deg) j["dip_std_deg"] = *s.dip_std_deg;
  if (s.mag_rotation_std_deg) j["mag_rotation_std_deg"] = vector_json(*s.mag_rotation_std_deg);
  j["warnings"] = s.warnings;
  return j;
}

ImuSummary imu_from_json(const json& j, TypedFields& typed) {
  ImuSummary s;
  if (j.contains("initial_still") && j["initial_still"].is_object()) {
    s.initial_start_s = typed.get(j["initial_still"], "imu.initial_still", "start_s", 0.0);
    s.initial_end_s = typed.get(j["initial_still"], "imu.initial_still", "end_s", 0.0);
    s.initial_source = typed.get(j["initial_still"], "imu.initial_still", "source", std::string());
    if (s.initial_source == "--init-static") s.initial_source = "given";  // the word of older files
  }
  s.threshold_factor = typed.get(j, "imu", "threshold_factor", 0.0);
  if (j.contains("threshold_sweep") && j["threshold_sweep"].is_array()) {
    for (const auto& t : j["threshold_sweep"]) {
      if (t.is_object())
        s.sweep.push_back({typed.get(t, "imu.threshold_sweep", "factor", 0.0),
                           typed.get(t, "imu.threshold_sweep", "poses", std::size_t{0}),
                           typed.get(t, "imu.threshold_sweep", "residual", 0.0)});
    }
  }
  if (j.contains("poses_s") && j["poses_s"].is_array()) {
    for (const auto& p : j["poses_s"]) {
      if (p.is_array() && p.size() == 2 && p[0].is_number() && p[1].is_number()) {
        s.poses_s.emplace_back(p[0].get<double>(), p[1].get<double>());
      }
    }
  }
  if (j.contains("dip_deg") && j["dip_deg"].is_number()) s.dip_deg = j["dip_deg"].get<double>();
  if (j.contains("dip_std_deg") && j["dip_std_deg"].is_number()) s.dip_std_deg = j["dip_std_deg"].get<double>();
  if (j.contains("mag_rotation_std_deg") && j["mag_rotation_std_deg"].is_array() &&
      j["mag_rotation_std_deg"].size() == 3) {
    const auto& v = j["mag_rotation_std_deg"];
    if (v[0].is_number() && v[1].is_number() && v[2].is_number()) {
      s.mag_rotation_std_deg = Eigen::Vector3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    }
  }
  if (j.contains("warnings") && j["warnings"].is_array()) {
    for (const auto& w : j["warnings"]) {
      if (w.is_string()) s.warnings.push_back(w.get<std::string>());
    }
  }
  return s;
}

json calibration_json(const Calibration& c) {
  json j;
  j["A"] = matrix_json(c.A);
  j["b"] = vector_json(c.b);
  if (c.A_std) j["A_std"] = matrix_json(*c.A_std);
  if (c.b_std) j["b_std"] = vector_json(*c.b_std);
  j["method"] = c.method;
  j["centered"] = c.centered;
  j["reference"] = c.reference;
  j["reference_estimated"] = c.reference_estimated;
  j["unit"] = c.unit;
  if (!c.input_unit.empty()) j["input_unit"] = c.input_unit;
  if (c.device_id) j["device_id"] = *c.device_id;
  if (c.temperature) j["temperature"] = *c.temperature;
  j["samples"] = c.samples;
  j["intervals"] = c.intervals;
  json stats;
  stats["norm_rms_before"] = c.stats.norm_rms_before;
  stats["norm_rms_after"] = c.stats.norm_rms_after;
  if (c.stats.axis_rms_after) stats["axis_rms_after"] = vector_json(*c.stats.axis_rms_after);
  if (c.stats.turn_misfit) {
    stats["turn_misfit_rad"] = {{"before", c.stats.turn_misfit->before_rad}, {"after", c.stats.turn_misfit->after_rad}};
  }
  stats["iterations"] = c.stats.iterations;
  stats["converged"] = c.stats.converged;
  if (c.stats.condition > 0) stats["condition"] = c.stats.condition;
  j["statistics"] = stats;
  j["options"] = c.options;
  j["warnings"] = c.warnings;
  if (c.magnetometer_quality) j["quality"] = quality_json(*c.magnetometer_quality);
  return j;
}

json thermal_json(const ThermalCalibration& t) {
  json j;
  j["convention"] = "bias(T) = sum_k c_k (clamp(T, T_min, T_max) - T_ref)^k, subtracted from x_m before b";
  j["T_ref"] = t.T_ref;
  j["T_min"] = t.T_min;
  j["T_max"] = t.T_max;
  j["order"] = t.order;
  j["order_reason"] = t.order_reason;
  json coefficients = json::array(), stds = json::array(), covariance = json::array();
  for (std::size_t a = 0; a < 3; ++a) {
    coefficients.push_back(t.coefficients[a]);
    stds.push_back(t.coefficients_std[a]);
    json rows = json::array();
    for (Eigen::Index r = 0; r < t.covariance[a].rows(); ++r) {
      json row = json::array();
      for (Eigen::Index c = 0; c < t.covariance[a].cols(); ++c) row.push_back(t.covariance[a](r, c));
      rows.push_back(row);
    }
    covariance.push_back(rows);
  }
  j["coefficients"] = coefficients;
  // A truth or a hand-written polynomial has no errors.
  if (!t.coefficients_std[0].empty()) j["coefficients_std"] = stds;
  if (t.covariance[0].rows() > 0) j["covariance"] = covariance;
  j["constant_is_bias"] = t.constant_is_bias;
  if (!t.unit.empty()) j["unit"] = t.unit;
  if (t.device_id) j["device_id"] = *t.device_id;
  j["residual_rms"] = vector_json(t.residual_rms);
  j["noise_inflation"] = t.noise_inflation;
  if (t.hysteresis) j["hysteresis"] = vector_json(*t.hysteresis);
  if (t.hysteresis_std) j["hysteresis_std"] = vector_json(*t.hysteresis_std);
  j["samples"] = t.samples;
  j["left_out"] = t.left_out;
  j["warnings"] = t.warnings;
  return j;
}

struct Reader {
  const std::string& path;

  Error error(const std::string& where, const std::string& what) const {
    return Error{fmt::format("{}: {}: {}", path, where, what)};
  }

  Expected<Eigen::Matrix3d> matrix(const json& j, const std::string& where) const {
    if (!j.is_array() || j.size() != 3) return error(where, "expected 3 rows of 3 numbers");
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r) {
      const json& row = j[static_cast<std::size_t>(r)];
      if (!row.is_array() || row.size() != 3) return error(where, fmt::format("row {}: expected 3 numbers", r + 1));
      for (int c = 0; c < 3; ++c) {
        const json& v = row[static_cast<std::size_t>(c)];
        if (!v.is_number() || !std::isfinite(v.get<double>())) {
          return error(where,
                       fmt::format("row {} column {}: found {}, expected a finite number", r + 1, c + 1, v.dump()));
        }
        m(r, c) = v.get<double>();
      }
    }
    return m;
  }

  Expected<Eigen::Vector3d> vector(const json& j, const std::string& where) const {
    if (!j.is_array() || j.size() != 3) return error(where, "expected 3 numbers");
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) {
      const json& e = j[static_cast<std::size_t>(k)];
      if (!e.is_number() || !std::isfinite(e.get<double>())) {
        return error(where, fmt::format("element {}: found {}, expected a finite number", k + 1, e.dump()));
      }
      v[k] = e.get<double>();
    }
    return v;
  }

  Expected<Calibration> calibration(const json& j, Sensor sensor) const {
    const std::string name(to_string(sensor));
    if (!j.is_object()) return error(name, "expected an object with A and b");
    if (!j.contains("A") || !j.contains("b")) return error(name, "expected both \"A\" (3x3) and \"b\" (3)");
    Calibration c;
    c.sensor = sensor;
    TypedFields typed(path);
    auto A = matrix(j["A"], name + ".A");
    if (!A) return A.error();
    c.A = *A;
    auto b = vector(j["b"], name + ".b");
    if (!b) return b.error();
    c.b = *b;
    if (j.contains("A_std")) {
      auto s = matrix(j["A_std"], name + ".A_std");
      if (!s) return s.error();
      c.A_std = *s;
    }
    if (j.contains("b_std")) {
      auto s = vector(j["b_std"], name + ".b_std");
      if (!s) return s.error();
      c.b_std = *s;
    }
    c.method = typed.get(j, name, "method", std::string("unknown"));
    c.centered = typed.get(j, name, "centered", true);
    c.reference = typed.get(j, name, "reference", 0.0);
    c.reference_estimated = typed.get(j, name, "reference_estimated", false);
    c.unit = typed.get(j, name, "unit", std::string());
    c.input_unit = typed.get(j, name, "input_unit", std::string());
    if (j.contains("device_id")) c.device_id = typed.get(j, name, "device_id", std::uint32_t{0});
    if (j.contains("temperature")) c.temperature = typed.get(j, name, "temperature", 0.0);
    c.samples = typed.get(j, name, "samples", std::size_t{0});
    c.intervals = typed.get(j, name, "intervals", std::size_t{0});
    if (j.contains("statistics") && j["statistics"].is_object()) {
      const json& s = j["statistics"];
      c.stats.norm_rms_before = typed.get(s, name + ".statistics", "norm_rms_before", 0.0);
      c.stats.norm_rms_after = typed.get(s, name + ".statistics", "norm_rms_after", 0.0);
      c.stats.iterations = typed.get(s, name + ".statistics", "iterations", 0);
      c.stats.converged = typed.get(s, name + ".statistics", "converged", true);
      c.stats.condition = typed.get(s, name + ".statistics", "condition", 0.0);
      if (s.contains("turn_misfit_rad") && s["turn_misfit_rad"].is_object()) {
        const json& m = s["turn_misfit_rad"];
        const std::string where = name + ".statistics.turn_misfit_rad";
        c.stats.turn_misfit = TurnMisfit{typed.get(m, where, "before", 0.0), typed.get(m, where, "after", 0.0)};
      } else if (c.sensor == Sensor::gyroscope && (c.method == "turns" || c.method == "imu") &&
                 c.stats.norm_rms_after > 0) {
        // Written before 2026-12-21, the turns' misfit in the norm's place.
        c.stats.turn_misfit = TurnMisfit{c.stats.norm_rms_before, c.stats.norm_rms_after};
        c.stats.norm_rms_before = c.stats.norm_rms_after = 0;
      }
    }
    if (j.contains("options") && j["options"].is_object()) {
      for (const auto& [k, v] : j["options"].items()) c.options[k] = v.is_string() ? v.get<std::string>() : v.dump();
    }
    if (j.contains("warnings") && j["warnings"].is_array()) {
      for (const auto& w : j["warnings"]) {
        if (w.is_string()) c.warnings.push_back(w.get<std::string>());
      }
    }
    if (j.contains("quality") && j["quality"].is_object()) {
      c.magnetometer_quality = quality_from_json(j["quality"], name + ".quality", typed);
    }
    if (typed.error()) return *typed.error();
    return c;
  }

  // Per axis a list of `count` finite numbers.
  Expected<std::array<std::vector<double>, 3>> axis_lists(const json& j, const std::string& where,
                                                          std::size_t count) const {
    if (!j.is_array() || j.size() != 3) return error(where, "expected 3 lists, one per axis");
    std::array<std::vector<double>, 3> out;
    for (std::size_t a = 0; a < 3; ++a) {
      const json& list = j[a];
      if (!list.is_array() || list.size() != count) {
        return error(where, fmt::format("axis {}: expected {} numbers (c0..c_order)", "xyz"[a], count));
      }
      for (std::size_t k = 0; k < count; ++k) {
        if (!list[k].is_number() || !std::isfinite(list[k].get<double>())) {
          return error(where, fmt::format("axis {} element {}: found {}, expected a finite number", "xyz"[a], k + 1,
                                          list[k].dump()));
        }
        out[a].push_back(list[k].get<double>());
      }
    }
    return out;
  }

  Expected<ThermalCalibration> thermal(const json& j, Sensor sensor) const {
    const std::string name = fmt::format("thermal.{}", to_string(sensor));
    if (!j.is_object()) return error(name, "expected an object with T_ref, T_min, T_max, order and coefficients");
    for (const char* key : {"T_ref", "T_min", "T_max", "order", "coefficients"}) {
      if (!j.contains(key)) return error(name, fmt::format("expected \"{}\"", key));
    }
    TypedFields typed(path);
    ThermalCalibration t;
    t.sensor = sensor;
    t.T_ref = typed.get(j, name, "T_ref", 0.0);
    t.T_min = typed.get(j, name, "T_min", 0.0);
    t.T_max = typed.get(j, name, "T_max", 0.0);
    t.order = typed.get(j, name, "order", 0);
    if (typed.error()) return *typed.error();
    if (!(t.T_min < t.T_max)) {
      return error(name, fmt::format("T_min {} and T_max {}: expected T_min < T_max", t.T_min, t.T_max));
    }
    if (t.order < 1 || t.order > 3) return error(name + ".order", fmt::format("found {}, expected 1, 2 or 3", t.order));
    for (const double T : {t.T_ref, t.T_min, t.T_max}) {
      if (T < -100 || T > 200) {
        return error(name, fmt::format("temperature {}: expected deg C within -100 to 200", T));
      }
    }
    const auto count = static_cast<std::size_t>(t.order + 1);
    auto c = axis_lists(j["coefficients"], name + ".coefficients", count);
    if (!c) return c.error();
    t.coefficients = *c;
    // The correction it makes stays a number over the range (it is clamped to it).
    for (int g = 0; g <= 16; ++g) {
      const double largest = t.bias(t.T_min + (t.T_max - t.T_min) * g / 16.0).cwiseAbs().maxCoeff();
      if (!(largest < 1e300)) {
        return error(name + ".coefficients", fmt::format("the polynomial reaches {} within {} to {} deg C, expected "
                                                         "a bias a double holds",
                                                         largest, t.T_min, t.T_max));
      }
    }
    if (j.contains("coefficients_std")) {
      auto s = axis_lists(j["coefficients_std"], name + ".coefficients_std", count);
      if (!s) return s.error();
      t.coefficients_std = *s;
    }
    if (j.contains("covariance")) {
      if (!j["covariance"].is_array() || j["covariance"].size() != 3) {
        return error(name + ".covariance", "expected 3 matrices, one per axis");
      }
      for (std::size_t a = 0; a < 3; ++a) {
        // The covariance of one axis is count x count: read as rows.
        const json& m = j["covariance"][a];
        if (!m.is_array() || m.size() != count) {
          return error(fmt::format("{}.covariance", name), fmt::format("axis {}: expected {} rows", "xyz"[a], count));
        }
        Eigen::MatrixXd cov(count, count);
        for (std::size_t r = 0; r < count; ++r) {
          if (!m[r].is_array() || m[r].size() != count) {
            return error(fmt::format("{}.covariance", name),
                         fmt::format("axis {} row {}: expected {} numbers", "xyz"[a], r + 1, count));
          }
          for (std::size_t k = 0; k < count; ++k) {
            if (!m[r][k].is_number() || !std::isfinite(m[r][k].get<double>())) {
              return error(
                  fmt::format("{}.covariance", name),
                  fmt::format("axis {} row {}: found {}, expected a finite number", "xyz"[a], r + 1, m[r][k].dump()));
            }
            cov(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = m[r][k].get<double>();
          }
        }
        t.covariance[a] = cov;
      }
    }
    t.order_reason = typed.get(j, name, "order_reason", std::string());
    t.constant_is_bias = typed.get(j, name, "constant_is_bias", sensor == Sensor::gyroscope);
    t.unit = typed.get(j, name, "unit", std::string());
    if (j.contains("device_id")) t.device_id = typed.get(j, name, "device_id", std::uint32_t{0});
    t.noise_inflation = typed.get(j, name, "noise_inflation", 1.0);
    t.samples = typed.get(j, name, "samples", std::size_t{0});
    t.left_out = typed.get(j, name, "left_out", std::size_t{0});
    if (j.contains("residual_rms")) {
      auto v = vector(j["residual_rms"], name + ".residual_rms");
      if (!v) return v.error();
      t.residual_rms = *v;
    }
    for (const char* key : {"hysteresis", "hysteresis_std"}) {
      if (!j.contains(key)) continue;
      auto v = vector(j[key], fmt::format("{}.{}", name, key));
      if (!v) return v.error();
      (std::string_view(key) == "hysteresis" ? t.hysteresis : t.hysteresis_std) = *v;
    }
    if (j.contains("warnings") && j["warnings"].is_array()) {
      for (const auto& w : j["warnings"]) {
        if (w.is_string()) t.warnings.push_back(w.get<std::string>());
      }
    }
    if (typed.error()) return *typed.error();
    return t;
  }
};

}  // namespace

std::string to_json(const CalibrationFile& file, int indent) {
  json j;
  j["triax_version"] = kVersion;
  j["convention"] = kConvention;
  for (Sensor s : kAllSensors) {
    if (file[s]) j[std::string(to_string(s))] = calibration_json(*file[s]);
  }
  for (Sensor s : kAllSensors) {
    if (file.thermal[s]) {
      j["thermal"][std::string(to_string(s))] = thermal_json(*file.thermal[s]);
    }
  }
  if (file.imu) j["imu"] = imu_json(*file.imu);
  return j.dump(indent) + "\n";
}

Expected<CalibrationFile> calibration_from_json(const std::string& text, const std::string& path) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    // Turn the byte offset into a line and column.
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    const auto colon = what.rfind(": ");
    if (colon != std::string::npos) what = what.substr(colon + 2);
    return Error{fmt::format("{}:{}:{}: not valid JSON: {}", path, line, column, what)};
  } catch (const json::exception& e) {
    // A number beyond the largest double (1e505) is valid JSON that no double holds.
    std::string what = e.what();
    const auto bracket = what.find("] ");
    if (bracket != std::string::npos) what = what.substr(bracket + 2);
    return Error{fmt::format("{}: {}, expected numbers a double holds", path, what)};
  }
  if (!j.is_object()) return Error{fmt::format("{}: expected a JSON object with sensor entries", path)};
  const Reader reader{path};
  CalibrationFile file;
  bool any = false;
  for (Sensor s : kAllSensors) {
    const std::string name(to_string(s));
    if (!j.contains(name)) continue;
    auto c = reader.calibration(j[name], s);
    if (!c) return c.error();
    file[s] = std::move(*c);
    any = true;
  }
  if (j.contains("thermal")) {
    if (!j["thermal"].is_object()) return Error{fmt::format("{}: thermal: expected an object of sensors", path)};
    for (Sensor s : kAllSensors) {
      const std::string name(to_string(s));
      if (!j["thermal"].contains(name)) continue;
      auto t = reader.thermal(j["thermal"][name], s);
      if (!t) return t.error();
      file.thermal[s] = std::move(*t);
      any = true;
    }
  }
  if (!any) {
    return Error{
        fmt::format("{}: found no \"accelerometer\", \"gyroscope\", \"magnetometer\" or \"thermal\" entry", path)};
  }
  if (j.contains("imu") && j["imu"].is_object()) {
    TypedFields typed(path);
    file.imu = imu_from_json(j["imu"], typed);
    if (typed.error()) return *typed.error();
  }
  return file;
}

Expected<CalibrationFile> read_calibration(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{fmt::format("{}: cannot open: {}", path, std::strerror(errno))};
  std::stringstream buffer;
  buffer << in.rdbuf();
  return calibration_from_json(buffer.str(), path);
}

Status write_calibration(const std::string& path, const CalibrationFile& file) {
  return write_file_atomically(path, to_json(file));
}

}  // namespace triax::io
