// triax allan FILE [--sensor gyro|accel|mag] -o ALLAN.json
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <optional>

#include "cli_common.hpp"
#include "triax/core/version.hpp"
#include "triax/io/atomic_file.hpp"
#include "triax/noise/allan_curve.hpp"
#include "triax/noise/noise_fit.hpp"

namespace triax::cli {
namespace {

// Streamed from the file, with a progress line on a terminal.
Expected<AllanCurve> compute(const std::string& path, const InputFlags& in, Sensor sensor, const AllanOptions& options,
                             TimeWindow window) {
  auto load = load_options(in, sensor, {sensor});
  if (!load) return load.error();
  const bool tty = stderr_is_terminal();
  int last = -1;
  if (tty) {
    load->progress = [&](std::uint64_t done, std::uint64_t total) {
      const int pct = total ? static_cast<int>(100 * done / total) : 100;
      if (pct == last) return;
      last = pct;
      std::fprintf(err_stream(), "\r%s: %3d%%", path.c_str(), pct);
      std::fflush(err_stream());
    };
  }
  auto curve = allan_of_file(path, sensor, *load, options, window);
  if (tty) std::fprintf(err_stream(), "\r\033[K");
  return curve;
}

std::array<NoiseFit, 3> fit_axes(const AllanCurve& c) {
  std::array<NoiseFit, 3> fits;
  for (std::size_t k = 0; k < 3; ++k) fits[k] = fit_noise(c.tau, c.adev[k], c.m, c.samples);
  return fits;
}

nlohmann::json optional_json(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

nlohmann::json parameters_json(const std::array<NoiseFit, 3>& fits) {
  nlohmann::json j;
  const char* axes[3] = {"x", "y", "z"};
  for (std::size_t k = 0; k < 3; ++k) {
    const NoiseFit& fit = fits[k];
    for (const NoiseParameter& p : fit.parameters) {
      nlohmann::json e;
      e["present"] = p.present;
      e["value"] = p.value;
      e["ci95"] = {p.lower, p.upper};
      e["region_s"] = {p.tau_from, p.tau_to};
      e["tau_read_s"] = p.tau_read;
      e["edf"] = p.edf;
      j[axes[k]][std::string(to_string(p.term))] = e;
    }
    const ConventionalNoise& c = fit.conventional;
    j[axes[k]]["conventional"] = {{"white_noise", optional_json(c.white_noise)},
                                  {"bias_instability", optional_json(c.bias_instability)},
                                  {"bias_instability_tau_s", optional_json(c.bias_instability_tau_s)},
                                  {"rate_random_walk", optional_json(c.rate_random_walk)}};
    j[axes[k]]["fit_region_s"] = {fit.fit_from_s, fit.fit_to_s};
    j[axes[k]]["filter"] = {
        {"points_left_out", fit.filtered_points}, {"bends_to_s", fit.filtered_to_s}, {"tail", fit.filter_term}};
    nlohmann::json unexplained = nlohmann::json::array();
    for (const UnexplainedRange& r : fit.goodness.unexplained) {
      unexplained.push_back({{"tau_s", {r.tau_from, r.tau_to}}, {"curve", r.above ? "above" : "below"}});
    }
    j[axes[k]]["goodness_of_fit"] = {{"chi_square", fit.goodness.chi_square},
                                     {"dof", fit.goodness.dof},
                                     {"p_value", fit.goodness.p_value},
                                     {"unexplained", unexplained}};
  }
  return j;
}

// What a user should know about an axis's curve, in words.
std::vector<std::string> curve_warnings(const std::array<NoiseFit, 3>& fits, Sensor sensor) {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < 3; ++k) {
    const NoiseFit& fit = fits[k];
    const char axis = "xyz"[k];
    if (fit.filtered_points > 0) {
      out.push_back(fmt::format(
          "{} {}: the sensor's own filter bends the curve below the -1/2 line up to tau {:.3g} s; those {} points are "
          "left out of the fit (the white noise read there would be too low)",
          to_string(sensor), axis, fit.filtered_to_s, fit.filtered_points));
    }
    for (const UnexplainedRange& r : fit.goodness.unexplained) {
      out.push_back(fmt::format(
          "{} {}: the noise model does not explain tau {:.3g}-{:.3g} s, where the curve lies {} it ({}); chi-square "
          "{:.1f} for {:.0f} degrees of freedom",
          to_string(sensor), axis, r.tau_from, r.tau_to, r.above ? "above" : "below",
          r.above ? "a temperature change, a flicker floor or a disturbance during the recording?"
                  : "a periodic disturbance, or filtering the model lacks?",
          fit.goodness.chi_square, fit.goodness.dof));
    }
  }
  return out;
}

// Kalibr's value for a term: the largest axis, at its interval's upper end (conservative,
// as Kalibr users inflate anyway); 0 when no axis resolves the term. `why` says where it came
// from.
double kalibr_value(const std::array<NoiseFit, 3>& fits, NoiseTerm term, std::string* why) {
  double v = 0;
  std::size_t axis = 3;
  for (std::size_t k = 0; k < 3; ++k) {
    const NoiseParameter& p = fits[k].parameters[static_cast<std::size_t>(term)];
    if (p.present && p.upper > v) v = p.upper, axis = k;
  }
  if (axis == 3) {
    *why = "not resolved by the recording: 0";
    return 0;
  }
  const NoiseFit& fit = fits[axis];
  const NoiseParameter& p = fit.parameters[static_cast<std::size_t>(term)];
  *why = fmt::format(
      "axis {}: IEEE 952 fit read at tau {:.3g} s in its region {:.3g}-{:.3g} s, upper end of [{:.4g}, "
      "{:.4g}]",
      "xyz"[axis], p.tau_read, p.tau_from, p.tau_to, p.lower, p.upper);
  if (fit.filtered_points > 0)
    *why += fmt::format("; above the sensor's filter, which bends the curve up to {:.3g} s", fit.filtered_to_s);
  const auto& conventional =
      term == NoiseTerm::random_walk ? fit.conventional.white_noise : fit.conventional.rate_random_walk;
  if (conventional) *why += fmt::format("; the conventional line reads {:.4g}", *conventional);
  return v;
}

nlohmann::json curve_json(const AllanCurve& c) {
  nlohmann::json j;
  j["rate_hz"] = c.rate_hz;
  j["samples"] = c.samples;
  j["tau"] = c.tau;
  j["m"] = c.m;
  j["pairs"] = c.pairs;
  j["adev"]["x"] = c.adev[0];
  j["adev"]["y"] = c.adev[1];
  j["adev"]["z"] = c.adev[2];
  return j;
}

}  // namespace

Command add_allan_command(CLI::App& root) {
  struct Flags {
    std::string input, output;
    std::string sensor = "gyro";
    AllanOptions allan;
    InputFlags in;
    std::string kalibr;
    std::string rostopic = "/imu0";
    TimeWindow window;
    std::string taus;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("allan", "Overlapping Allan deviation of a still recording");
  app->footer(
      "Inputs: the text formats, or .npy (float32/float64, N x K).\n"
      "Example: triax allan still.npy --sensor gyro --rate 200 -o allan.json");
  app->add_option("FILE", f->input, "Still recording (text or .npy)")->required();
  app->add_option("-o,--output", f->output, "Write ALLAN.json here (default: print it)");
  app->add_option("--sensor", f->sensor, "gyro, accel or mag, or a list: gyro,accel")->capture_default_str();
  app->add_option("--per-decade", f->allan.per_decade, "Averaging factors per decade")->capture_default_str();
  app->add_option("--taus", f->taus,
                  "Averaging factors as allantools spaces them: octave (1, 2, 4, ...), decade (1, 2, 4, 10, 20, ...), "
                  "all (every one), or a count per decade");
  app->add_option("--max-factor", f->allan.max_factor, "Largest averaging factor (default: (N - 1) / 2)");
  add_input_flags(app, f->in);
  app->add_option("--start", f->window.start_s, "Use the samples from this time on (s from the first)");
  app->add_option("--end", f->window.end_s, "Use the samples before this time (s from the first)");
  app->add_option("--kalibr", f->kalibr, "Also write Kalibr's imu.yaml (needs --sensor gyro,accel in rad/s, m/s^2)");
  app->add_option("--rostopic", f->rostopic, "rostopic for --kalibr")->capture_default_str();
  return {app, [f]() -> int {
            if (!f->taus.empty()) {
              if (f->taus == "octave") {
                f->allan.spacing = TauSpacing::octave;
              } else if (f->taus == "decade") {
                f->allan.spacing = TauSpacing::decade;
              } else if (f->taus == "all") {
                f->allan.spacing = TauSpacing::all;
              } else {
                char* end = nullptr;
                const long count = std::strtol(f->taus.c_str(), &end, 10);
                if (*end != '\0' || count < 1 || count > 1000) {
                  return fail(Error{
                      fmt::format("--taus {}: expected octave, decade, all or a count per decade 1..1000", f->taus)});
                }
                f->allan.per_decade = static_cast<int>(count);
              }
            }
            if (f->allan.per_decade < 1 || f->allan.per_decade > 1000) {
              return fail(Error{fmt::format("--per-decade {}: expected 1..1000", f->allan.per_decade)});
            }
            std::vector<Sensor> sensors;
            for (std::size_t pos = 0; pos <= f->sensor.size();) {
              std::size_t comma = f->sensor.find(',', pos);
              if (comma == std::string::npos) comma = f->sensor.size();
              const auto s = sensor_from_string(f->sensor.substr(pos, comma - pos));
              if (!s)
                return fail(Error{fmt::format("--sensor {}: expected gyro, accel or mag (or a list)", f->sensor)});
              sensors.push_back(*s);
              pos = comma + 1;
            }
            nlohmann::json j;
            j["triax_version"] = kVersion;
            j["file"] = f->input;
            PerSensor<std::optional<std::array<NoiseFit, 3>>> fits;
            std::string summary;
            double rate = 0;
            for (Sensor sensor : sensors) {
              auto curve = compute(f->input, f->in, sensor, f->allan, f->window);
              if (!curve) return fail(curve.error());
              rate = curve->rate_hz;
              const auto axes = fit_axes(*curve);
              fits[sensor] = axes;
              nlohmann::json c = curve_json(*curve);
              c["parameters"] = parameters_json(axes);
              const auto warnings = curve_warnings(axes, sensor);
              c["warnings"] = warnings;
              for (const auto& w : warnings) warn(w);
              j[std::string(to_string(sensor))] = c;
              summary += fmt::format("{} of {}: {} samples at {:.6g} Hz, {} averaging times from {:.4g} to {:.4g} s\n",
                                     to_string(sensor), f->input, curve->samples, curve->rate_hz, curve->tau.size(),
                                     curve->tau.front(), curve->tau.back());
              for (std::size_t t = 0; t < std::size(kNoiseTerms); ++t) {
                std::string row = fmt::format("  {:<18}", to_string(kNoiseTerms[t]));
                for (std::size_t k = 0; k < 3; ++k) {
                  const NoiseParameter& p = axes[k].parameters[t];
                  row += p.present ? fmt::format(" {:>10.4g} [{:.3g}, {:.3g}]", p.value, p.lower, p.upper)
                                   : fmt::format(" {:>10}", "-");
                }
                summary += row + "\n";
              }
              std::string conventional = "  conventional (N at 1 s, B = min/0.664, K at 3 s):";
              for (std::size_t k = 0; k < 3; ++k) {
                const ConventionalNoise& cn = axes[k].conventional;
                const auto text = [](const std::optional<double>& v) { return v ? fmt::format("{:.4g}", *v) : "-"; };
                conventional +=
                    fmt::format(" {}: {}, {} at {} s, {};", "xyz"[k], text(cn.white_noise), text(cn.bias_instability),
                                text(cn.bias_instability_tau_s), text(cn.rate_random_walk));
              }
              summary += conventional + "\n";
            }
            if (!f->kalibr.empty()) {
              const auto& gyro = fits[Sensor::gyroscope];
              const auto& acc = fits[Sensor::accelerometer];
              if (!gyro || !acc) return fail(Error{"--kalibr needs both sensors: --sensor gyro,accel"});
              std::string why[4];
              const double values[4] = {kalibr_value(*acc, NoiseTerm::random_walk, &why[0]),
                                        kalibr_value(*acc, NoiseTerm::rate_random_walk, &why[1]),
                                        kalibr_value(*gyro, NoiseTerm::random_walk, &why[2]),
                                        kalibr_value(*gyro, NoiseTerm::rate_random_walk, &why[3])};
              const std::string yaml = fmt::format(
                  "# Written by triax {} from {}: the largest axis of each at the upper end of its 95 %\n"
                  "# interval; 0 where the data did not resolve the term. Inputs in rad/s and m/s^2.\n"
                  "# Noise densities are the white (random walk) term read where the curve is unfiltered, the\n"
                  "# random walks the rate random walk term (continuous-time values, as Kalibr expects).\n"
                  "# accelerometer_noise_density: {}\n"
                  "# accelerometer_random_walk: {}\n"
                  "# gyroscope_noise_density: {}\n"
                  "# gyroscope_random_walk: {}\n"
                  "accelerometer_noise_density: {:.6e}  # m/s^2/sqrt(Hz)\n"
                  "accelerometer_random_walk: {:.6e}    # m/s^3/sqrt(Hz)\n"
                  "gyroscope_noise_density: {:.6e}      # rad/s/sqrt(Hz)\n"
                  "gyroscope_random_walk: {:.6e}        # rad/s^2/sqrt(Hz)\n"
                  "rostopic: {}\n"
                  "update_rate: {:.6g}\n",
                  kVersion, f->input, why[0], why[1], why[2], why[3], values[0], values[1], values[2], values[3],
                  f->rostopic, rate);
              if (auto s = io::write_file_atomically(f->kalibr, yaml); !s) return fail(s.error());
            }
            const std::string text = j.dump(2) + "\n";
            if (f->output.empty()) {
              fmt::print(out_stream(), "{}", text);
              return kExitOk;
            }
            if (auto s = io::write_file_atomically(f->output, text); !s) return fail(s.error());
            fmt::print(out_stream(), "{}written to {}{}\n", summary, f->output,
                       f->kalibr.empty() ? "" : " and " + f->kalibr);
            return kExitOk;
          }};
}

}  // namespace triax::cli
