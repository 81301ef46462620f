// triax evaluate IN CAL.json: the paper's figures before and after calibration.
#include <fmt/format.h>

#include <memory>

#include "cli_common.hpp"
#include "triax/io/calibration_json.hpp"

namespace triax::cli {

Command add_evaluate_command(CLI::App& root) {
  struct Flags {
    std::string input, calibration;
    bool json = false;
    std::string sensor;
    InputFlags in;
    StaticOptions still;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("evaluate", "The paper's error figures before and after calibration");
  app->footer("Example: triax evaluate rec.csv cal.json --json");
  app->add_option("IN", f->input, "Recording")->required();
  app->add_option("CAL", f->calibration, "Calibration file (CAL.json)")->required();
  app->add_flag("--json", f->json, "Print JSON");
  app->add_option("--sensor", f->sensor, "Evaluate only this sensor (accel, gyro, mag); a headerless x y z file is it");
  add_input_flags(app, f->in);
  add_static_flags(app, f->still);
  return {app, [f]() -> int {
            auto cal = io::read_calibration(f->calibration);
            if (!cal) return fail(cal.error());
            if (!f->sensor.empty()) {
              const auto only = sensor_from_string(f->sensor);
              if (!only) return fail(Error{fmt::format("--sensor {}: expected accel, gyro or mag", f->sensor)});
              if (!(*cal)[*only] && !cal->thermal[*only]) {
                return fail(Error{fmt::format("{}: has no {} calibration", f->calibration, to_string(*only))});
              }
              for (Sensor s : kAllSensors) {
                if (s == *only) continue;
                (*cal)[s].reset();
                cal->thermal[s].reset();
              }
            }
            std::optional<Sensor> primary;
            int count = 0;
            for (Sensor s : kAllSensors) {
              if ((*cal)[s] || cal->thermal[s]) {
                primary = s;
                ++count;
              }
            }
            if (count != 1) primary.reset();
            auto options = load_options(f->in, primary, {});
            if (!options) return fail(options.error());
            auto rec = load(f->input, *options);
            if (!rec) return fail(rec.error());
            if (auto s = check_calibrations_apply(*cal, *rec, f->calibration); !s) return fail(s.error());
            auto ev = evaluate(*rec, *cal, f->still);
            if (!ev) return fail(ev.error());
            if (f->json) {
              nlohmann::json j;
              for (const auto& s : ev->sensors) {
                nlohmann::json e;
                e["samples"] = s.samples;
                e["reference"] = s.reference;
                e["six_position"] = s.six_position;
                if (s.drift) {
                  const ThermalDrift& d = *s.drift;
                  e["thermal_drift"] = {{"T_min", d.T_min},
                                        {"T_max", d.T_max},
                                        {"minutes", d.minutes},
                                        {"before", {d.before[0], d.before[1], d.before[2]}},
                                        {"after", {d.after[0], d.after[1], d.after[2]}}};
                }
                if (s.thermal_only) {
                  j[std::string(to_string(s.sensor))] = e;
                  continue;
                }
                if (s.sensor == Sensor::gyroscope) {
                  e["before"]["still_rms"] = {s.before.still_rms[0], s.before.still_rms[1], s.before.still_rms[2]};
                  e["after"]["still_rms"] = {s.after.still_rms[0], s.after.still_rms[1], s.after.still_rms[2]};
                } else {
                  e["before"] = figures_json(s.before);
                  e["after"] = figures_json(s.after);
                }
                j[std::string(to_string(s.sensor))] = e;
              }
              fmt::print(out_stream(), "{}\n", j.dump(2));
              return kExitOk;
            }
            for (const auto& s : ev->sensors) {
              if (s.drift) {
                const ThermalDrift& d = *s.drift;
                fmt::print(
                    out_stream(),
                    "{}, drift with temperature ({:.1f} to {:.1f} deg C; RMS of {} one-minute still means about their "
                    "interval's): before {}, after {}\n",
                    to_string(s.sensor), d.T_min, d.T_max, d.minutes, vector_text(d.before), vector_text(d.after));
              }
              if (s.thermal_only) continue;
              if (s.sensor == Sensor::gyroscope) {
                fmt::print(out_stream(), "gyroscope, RMS over {} still samples: before {}, after {}\n", s.samples,
                           vector_text(s.before.still_rms), vector_text(s.after.still_rms));
                continue;
              }
              fmt::print(out_stream(), "{}, {} samples, reference {:.6g}\n", to_string(s.sensor), s.samples,
                         s.reference);
              fmt::print(out_stream(), "  {:>28} {:>10} {:>10}\n", "", "before", "after");
              if (s.six_position) {
                const char* rows[3] = {"x", "y", "z"};
                for (int r = 0; r < 3; ++r) {
                  fmt::print(out_stream(), "  {:>28} {:>10.5f} {:>10.5f}\n",
                             fmt::format("RMS calibrated - expected, {}", rows[r]), (*s.before.axis_rms)[r],
                             (*s.after.axis_rms)[r]);
                }
                fmt::print(out_stream(), "  {:>28} {:>10.5f} {:>10.5f}\n", "all", *s.before.overall_rms,
                           *s.after.overall_rms);
              }
              fmt::print(out_stream(), "  {:>28} {:>10.5f} {:>10.5f}\n", "RMS of 1 - |x|/reference", s.before.norm_rms,
                         s.after.norm_rms);
            }
            return kExitOk;
          }};
}

}  // namespace triax::cli
