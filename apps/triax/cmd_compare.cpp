// triax compare IN --sensor accel|mag: every method, with and without mean removal,
// in the layout of the paper's Tables 1 and 2.
#include <fmt/format.h>

#include <memory>

#include "cli_common.hpp"
#include "triax/io/calibration_json.hpp"

namespace triax::cli {
namespace {

std::string cell(const MethodOutcome& o, double value) {
  if (!o.calibration) return o.method == "frosio" ? "no conv." : "failed";
  return fmt::format("{:.5f}", value);
}

}  // namespace

nlohmann::json figures_json(const Figures& f) {
  nlohmann::json j;
  j["norm_rms"] = f.norm_rms;
  if (f.axis_rms) j["axis_rms"] = {(*f.axis_rms)[0], (*f.axis_rms)[1], (*f.axis_rms)[2]};
  if (f.overall_rms) j["overall_rms"] = *f.overall_rms;
  return j;
}

std::string comparison_text(const Comparison& cmp) {
  std::string out;
  const MethodOutcome& none = cmp.outcomes.front();
  if (cmp.sensor == Sensor::accelerometer) {
    for (bool center : {false, true}) {
      std::vector<const MethodOutcome*> cols = {&none};
      for (const auto& o : cmp.outcomes) {
        if (o.method != "none" && o.centered == center) cols.push_back(&o);
      }
      out += fmt::format("{} mean removal, RMS of {} ({} still samples, g = {:.6g})\n", center ? "with" : "without",
                         cmp.six_position ? "calibrated minus expected" : "1 - |a|/g", cmp.samples, cmp.reference);
      out += fmt::format("{:>6}", "RMS");
      for (const auto* o : cols) out += fmt::format(" {:>13}", o->method);
      out += "\n";
      if (cmp.six_position) {
        const char* rows[4] = {"x", "y", "z", "all"};
        for (int r = 0; r < 4; ++r) {
          out += fmt::format("{:>6}", rows[r]);
          for (const auto* o : cols) {
            const double v = o->calibration ? (r < 3 ? (*o->figures.axis_rms)[r] : *o->figures.overall_rms) : 0.0;
            out += fmt::format(" {:>13}", cell(*o, v));
          }
          out += "\n";
        }
      }
      out += fmt::format("{:>6}", "norm");
      for (const auto* o : cols) out += fmt::format(" {:>13}", cell(*o, o->figures.norm_rms));
      out += "\n\n";
    }
  } else {
    out += fmt::format("magnetometer, RMS of 1 - |h|/H over {} samples (H = {:.6g}{})\n", cmp.samples, cmp.reference,
                       cmp.reference_estimated ? ", estimated by li" : "");
    out += fmt::format("{:>22} {:>10}", "RMS", "none");
    std::vector<std::string> methods;
    for (const auto& o : cmp.outcomes) {
      if (o.method != "none" && !o.centered) methods.push_back(o.method);
    }
    for (const auto& m : methods) out += fmt::format(" {:>10}", m);
    out += "\n";
    for (bool center : {false, true}) {
      out += fmt::format("{:>22} {:>10}", center ? "with mean removal" : "without mean removal",
                         cell(none, none.figures.norm_rms));
      for (const auto& o : cmp.outcomes) {
        if (o.method != "none" && o.centered == center) out += fmt::format(" {:>10}", cell(o, o.figures.norm_rms));
      }
      out += "\n";
    }
    out += "\n";
  }
  for (const auto& o : cmp.outcomes) {
    if (!o.calibration)
      out += fmt::format("  {} ({}): {}\n", o.method, o.centered ? "centred" : "not centred", cli_words(o.failure));
  }
  return out;
}

nlohmann::json comparison_json(const Comparison& cmp) {
  nlohmann::json j;
  j["sensor"] = std::string(to_string(cmp.sensor));
  j["six_position"] = cmp.six_position;
  j["reference"] = cmp.reference;
  j["reference_estimated"] = cmp.reference_estimated;
  j["samples"] = cmp.samples;
  j["methods"] = nlohmann::json::array();
  for (const auto& o : cmp.outcomes) {
    nlohmann::json m;
    m["method"] = o.method;
    m["centered"] = o.centered;
    m["ok"] = o.calibration.has_value();
    if (o.calibration) {
      m["figures"] = figures_json(o.figures);
      m["A"] = nlohmann::json::array();
      for (int r = 0; r < 3; ++r)
        m["A"].push_back({o.calibration->A(r, 0), o.calibration->A(r, 1), o.calibration->A(r, 2)});
      m["b"] = {o.calibration->b[0], o.calibration->b[1], o.calibration->b[2]};
    } else {
      m["failure"] = cli_words(o.failure);
    }
    j["methods"].push_back(m);
  }
  return j;
}

Command add_compare_command(CLI::App& root) {
  struct Flags {
    std::string input;
    std::string sensor = "accel";
    double gravity = 1.0;
    double field = 0.0;
    bool json = false;
    InputFlags in;
    StaticOptions still;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("compare", "Run every method with and without mean removal (paper Tables 1, 2)");
  app->footer("Example: triax compare six.csv --sensor accel    |    triax compare tumble.csv --sensor mag --json");
  app->add_option("IN", f->input, "Recording")->required();
  app->add_option("--sensor", f->sensor, "accel or mag")->capture_default_str();
  app->add_option("--gravity", f->gravity, "Gravity in the output unit")->capture_default_str();
  app->add_option("--field", f->field, "Field strength (default: estimated by li)");
  app->add_flag("--json", f->json, "Print JSON");
  add_input_flags(app, f->in);
  add_static_flags(app, f->still);
  return {app, [f]() -> int {
            const auto sensor = sensor_from_string(f->sensor);
            if (!sensor || *sensor == Sensor::gyroscope) {
              return fail(Error{fmt::format("--sensor {}: expected accel or mag", f->sensor)});
            }
            auto rec = load_for(f->input, f->in, *sensor);
            if (!rec) return fail(rec.error());
            CalibrateOptions co;
            co.still = f->still;
            co.fit.reference = *sensor == Sensor::accelerometer ? f->gravity : f->field;
            auto cmp = compare_methods(*rec, *sensor, co);
            if (!cmp) return fail(cmp.error());
            if (f->json) {
              fmt::print(out_stream(), "{}\n", comparison_json(*cmp).dump(2));
            } else {
              fmt::print(out_stream(), "{}", comparison_text(*cmp));
            }
            return kExitOk;
          }};
}

}  // namespace triax::cli
