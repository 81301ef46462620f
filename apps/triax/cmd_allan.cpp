// triax allan FILE [--sensor gyro|accel|mag] -o ALLAN.json
#include <fmt/format.h>

#include <algorithm>
#include <memory>

#include "cli_common.hpp"
#include "triax/core/version.hpp"
#include "triax/io/atomic_file.hpp"
#include "triax/io/npy.hpp"
#include "triax/noise/allan_curve.hpp"

namespace triax::cli {
namespace {

// The time column of a .npy file gives the rate: the median step of its first rows.
Expected<double> npy_rate(const io::NpyHeader& header, int time_column) {
  std::vector<double> t;
  auto s = io::read_npy_columns(header, {time_column},
                                [&](const std::vector<std::vector<double>>& block, std::size_t rows, std::size_t) {
                                  if (t.size() < 100000) t.insert(t.end(), block[0].begin(), block[0].begin() + rows);
                                });
  if (!s) return s.error();
  std::vector<double> dt;
  for (std::size_t i = 1; i < t.size() && i < 100000; ++i) dt.push_back(t[i] - t[i - 1]);
  if (dt.empty()) return Error{fmt::format("{}: too few rows to find the sample rate", header.path)};
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  const double step = dt[dt.size() / 2];
  if (!(step > 0)) return Error{fmt::format("{}: the time column does not increase", header.path)};
  return 1.0 / step;
}

Expected<AllanCurve> compute(const std::string& path, const InputFlags& in, Sensor sensor,
                             const AllanOptions& options) {
  if (!io::is_npy_path(path)) {
    auto rec = load_for(path, in, sensor);
    if (!rec) return rec.error();
    return allan_of_recording(*rec, sensor, options);
  }
  auto header = io::inspect_npy(path);
  if (!header) return header.error();
  // Columns as for a headerless text file: 3 = x y z, 4 = t x y z, else --columns.
  io::TextFormat format;
  format.path = path;
  if (header->cols == 4) {
    format.names = {"t", "x", "y", "z"};
  } else if (header->cols == 3) {
    format.names = {"x", "y", "z"};
  } else {
    for (std::size_t c = 0; c < header->cols; ++c) format.names.push_back(std::to_string(c + 1));
  }
  auto map = io::resolve_columns(format, in.columns, sensor);
  if (!map) return map.error();
  if (!(*map)[sensor]) {
    const char p = column_prefix(sensor);
    return Error{fmt::format("{}: an array of {} columns; name the {} columns with --columns {p}x=N,{p}y=N,{p}z=N",
                             path, header->cols, to_string(sensor), fmt::arg("p", p))};
  }
  double rate = in.rate;
  if (map->time && !(rate > 0)) {
    auto r = npy_rate(*header, *map->time);
    if (!r) return r.error();
    rate = *r;
  }
  const bool tty = stderr_is_terminal();
  io::ProgressCallback progress;
  if (tty) {
    progress = [&](std::uint64_t done, std::uint64_t total) {
      static int last = -1;
      const int pct = total ? static_cast<int>(100 * done / total) : 100;
      if (pct == last) return;
      last = pct;
      std::fprintf(stderr, "\r%s: %3d%%", path.c_str(), pct);
      std::fflush(stderr);
    };
  }
  auto curve = allan_of_npy(*header, sensor, *(*map)[sensor], rate, options, progress);
  if (tty) std::fprintf(stderr, "\r\033[K");
  return curve;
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
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("allan", "Overlapping Allan deviation of a still recording");
  app->footer(
      "Inputs: the text formats, or .npy (float32/float64, N x K).\n"
      "Example: triax allan still.npy --sensor gyro --rate 200 -o allan.json");
  app->add_option("FILE", f->input, "Still recording (text or .npy)")->required();
  app->add_option("-o,--output", f->output, "Write ALLAN.json here (default: print it)");
  app->add_option("--sensor", f->sensor, "gyro, accel or mag")->capture_default_str();
  app->add_option("--per-decade", f->allan.per_decade, "Averaging factors per decade")->capture_default_str();
  app->add_option("--max-factor", f->allan.max_factor, "Largest averaging factor (default: (N - 1) / 2)");
  add_input_flags(app, f->in);
  return {app, [f]() -> int {
            const auto sensor = sensor_from_string(f->sensor);
            if (!sensor) return fail(Error{fmt::format("--sensor {}: expected gyro, accel or mag", f->sensor)});
            auto curve = compute(f->input, f->in, *sensor, f->allan);
            if (!curve) return fail(curve.error());
            nlohmann::json j;
            j["triax_version"] = kVersion;
            j["file"] = f->input;
            j[std::string(to_string(*sensor))] = curve_json(*curve);
            const std::string text = j.dump(2) + "\n";
            if (f->output.empty()) {
              fmt::print("{}", text);
              return kExitOk;
            }
            if (auto s = io::write_file_atomically(f->output, text); !s) return fail(s.error());
            fmt::print("{}: {} samples at {:.6g} Hz, {} averaging times from {:.4g} to {:.4g} s\n", f->input,
                       curve->samples, curve->rate_hz, curve->tau.size(), curve->tau.front(), curve->tau.back());
            fmt::print("{:>12} {:>14} {:>14} {:>14}\n", "tau s", "adev x", "adev y", "adev z");
            const std::size_t step = std::max<std::size_t>(1, curve->tau.size() / 12);
            for (std::size_t k = 0; k < curve->tau.size(); k += step) {
              fmt::print("{:>12.5g} {:>14.6g} {:>14.6g} {:>14.6g}\n", curve->tau[k], curve->adev[0][k],
                         curve->adev[1][k], curve->adev[2][k]);
            }
            fmt::print("written to {}\n", f->output);
            return kExitOk;
          }};
}

}  // namespace triax::cli
