// triax static FILE: the still intervals found, so users can see what a fit will use.
#include <fmt/format.h>

#include <memory>

#include "cli_common.hpp"

namespace triax::cli {

Command add_static_command(CLI::App& root) {
  struct Flags {
    std::string input;
    InputFlags in;
    StaticOptions still;
    bool json = false;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("static", "List the still intervals of a recording");
  app->footer("Example: triax static rec.csv --min-static 2 --json");
  app->add_option("FILE", f->input, "Recording (CSV, TSV or whitespace-separated)")->required();
  add_input_flags(app, f->in);
  add_static_flags(app, f->still);
  app->add_flag("--json", f->json, "Print JSON instead of a table");
  return {app, [f]() -> int {
            auto options = load_options(f->in, Sensor::accelerometer, {});
            if (!options) return fail(options.error());
            auto rec = load(f->input, *options);
            if (!rec) return fail(rec.error());
            auto det = detect_static(*rec, f->still);
            if (!det) return fail(det.error());
            if (f->json) {
              nlohmann::json j;
              j["file"] = f->input;
              j["rate_hz"] = rec->rate_hz;
              j["window_samples"] = det->window;
              j["noise_source"] = det->noise_source;
              for (Sensor s : kAllSensors) {
                if (!det->used[s]) continue;
                j["noise_variance"][std::string(to_string(s))] = det->noise_variance[s];
                j["threshold"][std::string(to_string(s))] = det->threshold[s];
              }
              if (det->initial) {
                j["initial_still"] = {rec->time_s(det->initial->first), rec->time_s(det->initial->second - 1)};
              }
              j["intervals"] = intervals_json(*rec, *det);
              fmt::print(out_stream(), "{}\n", j.dump(2));
              return kExitOk;
            }
            fmt::print(out_stream(), "{}: {} samples at {:.6g} Hz, {} still interval{}\n", f->input, rec->size(),
                       rec->rate_hz, det->intervals.size(), det->intervals.size() == 1 ? "" : "s");
            fmt::print(out_stream(), "noise level from the {}", det->noise_source);
            if (det->initial) {
              fmt::print(out_stream(), " ({:.2f}-{:.2f} s)", rec->time_s(det->initial->first),
                         rec->time_s(det->initial->second - 1));
            }
            fmt::print(out_stream(), "\n");
            const Sensor shown = rec->has(Sensor::accelerometer) ? Sensor::accelerometer : Sensor::gyroscope;
            fmt::print(out_stream(), "{:>4} {:>10} {:>10} {:>8}   mean {} (x, y, z)\n", "#", "start s", "end s",
                       "samples", to_string(shown));
            int k = 0;
            for (const auto& iv : det->intervals) {
              const auto& m = *iv.mean[shown];
              fmt::print(out_stream(), "{:>4} {:>10.3f} {:>10.3f} {:>8}   {:12.6g} {:12.6g} {:12.6g}\n", ++k,
                         rec->time_s(iv.begin), rec->time_s(iv.end - 1), iv.size(), m[0], m[1], m[2]);
            }
            return kExitOk;
          }};
}

}  // namespace triax::cli
