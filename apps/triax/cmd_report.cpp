// triax report IN [CAL.json] -o report.html [--png DIR]
#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "calibrate_imu.hpp"
#include "cli_common.hpp"
#include "field_angle_check.hpp"
#include "report/html_page.hpp"
#include "report/report_data.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/fit/imu_calibration.hpp"
#include "triax/io/atomic_file.hpp"
#include "triax/io/calibration_json.hpp"

namespace triax::cli {
namespace {

// A Chromium to photograph the figures with: $TRIAX_CHROMIUM, else the usual names.
std::string find_chromium() {
  if (const char* env = std::getenv("TRIAX_CHROMIUM"); env && *env) return env;
  for (const char* name : {"chromium", "chromium-browser", "google-chrome", "google-chrome-stable"}) {
    const char* path = std::getenv("PATH");
    std::string dirs = path ? path : "/usr/bin";
    for (std::size_t pos = 0; pos <= dirs.size();) {
      const std::size_t colon = std::min(dirs.find(':', pos), dirs.size());
      const std::filesystem::path candidate = std::filesystem::path(dirs.substr(pos, colon - pos)) / name;
      if (std::filesystem::exists(candidate)) return candidate.string();
      pos = colon + 1;
    }
  }
  return "";
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The window height that holds figure `id` drawn alone (report.js sizes them).
int figure_height(const std::string& id) {
  const auto ends_with = [&](const std::string& tail) {
    return id.size() >= tail.size() && id.compare(id.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (ends_with("-before") || ends_with("-after")) return 790;
  if (ends_with("-coverage")) return 620;
  return 480;
}

// One PNG per figure: the report opened with #only=ID in headless Chromium.
Status write_pngs(const std::string& html, const std::vector<std::string>& ids, const std::string& dir) {
  const std::string chromium = find_chromium();
  if (chromium.empty()) {
    return Error{"--png needs Chromium (apt-get install chromium, or set TRIAX_CHROMIUM to a Chrome binary)"};
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return Error{fmt::format("{}: cannot create: {}", dir, ec.message())};
  const std::string url = "file://" + std::filesystem::absolute(html).string();
  const auto profile = std::filesystem::temp_directory_path() / fmt::format("triax-chromium-{}", ::getpid());
  for (const std::string& id : ids) {
    const std::string png = (std::filesystem::path(dir) / (id + ".png")).string();
    const std::string command = fmt::format(
        "{} --headless --no-sandbox --disable-gpu --disable-background-networking --disable-component-update "
        "--disable-sync --no-first-run --hide-scrollbars --user-data-dir={} --window-size=1140,{} --screenshot={} {} "
        ">/dev/null 2>&1",
        shell_quote(chromium), shell_quote(profile.string()), figure_height(id), shell_quote(png),
        shell_quote(url + "#only=" + id));
    if (std::system(command.c_str()) != 0 || !std::filesystem::exists(png)) {
      std::filesystem::remove_all(profile, ec);
      return Error{fmt::format("{}: Chromium could not render figure {} ({})", png, id, chromium)};
    }
  }
  std::filesystem::remove_all(profile, ec);
  return Ok{};
}

// The figure ids the page will draw, in its order (report.js names them the same way).
std::vector<std::string> figure_ids(const nlohmann::json& data) {
  std::vector<std::string> ids;
  if (data.contains("timeseries")) {
    for (const auto& [name, series] : data["timeseries"]["sensors"].items()) ids.push_back("timeseries-" + name);
  }
  for (const auto& [name, sensor] : data["sensors"].items()) {
    if (sensor.contains("cloud")) ids.push_back(name + "-before");
    if (sensor.contains("cloud") && sensor["cloud"].contains("calibrated")) ids.push_back(name + "-after");
    if (sensor.contains("norm_error")) ids.push_back(name + "-norm-error");
    if (sensor.contains("coverage") || sensor.contains("turn_coverage")) ids.push_back(name + "-coverage");
  }
  if (data.contains("thermal")) {
    for (const auto& [name, t] : data["thermal"].items()) {
      for (const char* axis : {"x", "y", "z"}) ids.push_back(name + "-thermal-" + axis);
    }
  }
  if (data.contains("allan")) ids.push_back("allan");
  return ids;
}

}  // namespace

Command add_report_command(CLI::App& root) {
  struct Flags {
    std::string input, calibration, output, png, sensor;
    double gravity = 1.0;
    double field = 0.0;
    std::size_t max_points = 10000;
    bool imu = false;
    ImuFlags imu_files;
    MagFlags mag;
    InputFlags in;
    StaticOptions still;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("report", "A self-contained HTML report with the calibration's plots");
  app->footer(
      "Runs the calibration of every sensor in IN (or shows CAL.json's) and writes one HTML file that works offline.\n"
      "Example: triax report tumble.csv -o report.html --png figures/\n"
      "         triax report --accel acc.txt --gyro gyro.txt --gravity 9.81744 -o report.html");
  app->add_option("IN", f->input, "Recording (or, with --accel/--gyro files, CAL.json)");
  app->add_option("CAL", f->calibration, "Calibration file to show (default: calibrate here)");
  app->add_option("-o,--output", f->output, "The HTML file to write")->required();
  app->add_option("--png", f->png, "Also write each figure as DIR/ID.png (needs Chromium)");
  app->add_option("--sensor", f->sensor, "The sensor of a headerless x y z file (accel, gyro, mag)");
  app->add_option("--gravity", f->gravity, "Gravity in the accelerometer's output unit")->capture_default_str();
  app->add_option("--field", f->field, "Field strength in the magnetometer's output unit (default: estimated)");
  app->add_option("--max-points", f->max_points, "Points per figure at most (display only)")->capture_default_str();
  app->add_flag("--imu", f->imu,
                "Calibrate all sensors together as `calibrate imu` does (initial rest, 12 or more poses)");
  add_input_flags(app, f->in);
  add_static_flags(app, f->still);
  add_imu_flags(app, f->imu_files);
  add_mag_flags(app, f->mag);
  return {
      app, [f]() -> int {
        std::optional<Sensor> primary;
        if (!f->sensor.empty()) {
          primary = sensor_from_string(f->sensor);
          if (!primary) return fail(Error{fmt::format("--sensor {}: expected accel, gyro or mag", f->sensor)});
        }
        if (!(f->gravity > 0) || !(f->field >= 0) || f->max_points < 100) {
          return fail(Error{"--gravity must be > 0, --field >= 0 and --max-points at least 100"});
        }
        FitOptions mag_fit;
        mag_fit.reference = f->field;
        mag_fit.unit = f->field > 0 ? "units of --field" : "input units";
        const auto mag_options = triax::cli::mag_options(f->mag, mag_fit);
        if (!mag_options) return fail(mag_options.error());
        // Sensors in separate files are an IMU calibration; the one positional is then CAL.json.
        const ImuFlags& files = f->imu_files;
        const bool separate = !files.accel.empty() || !files.gyro.empty();
        if (separate) {
          if (!f->calibration.empty())
            return fail(Error{"with --accel/--gyro files the recording is those files: give at most CAL.json besides"});
          std::swap(f->input, f->calibration);
        } else if (f->input.empty()) {
          return fail(Error{"report needs IN, or --accel ACC --gyro GYRO [--mag MAG]"});
        }
        f->imu = f->imu || separate || !files.mag.empty();
        const std::string source = separate ? files.accel + " + " + files.gyro : f->input;
        auto loaded = [&]() -> Expected<ImuRecording> {
          if (f->imu) return load_imu_recording(f->input, f->in, files);
          auto options = load_options(f->in, primary, {});
          if (!options) return options.error();
          auto one = load(f->input, *options);
          if (!one) return one.error();
          return ImuRecording{std::move(*one), std::nullopt, {}};
        }();
        if (!loaded) return fail(loaded.error());
        const io::Recording& rec = loaded->imu;
        const io::Recording* mag = loaded->magnetometer ? &*loaded->magnetometer : nullptr;

        ReportInput in;
        in.recording = &rec;
        in.magnetometer = mag;
        in.still = f->still;
        in.max_points = f->max_points;
        in.command = command_line();
        if (!f->calibration.empty()) {
          auto file = io::read_calibration(f->calibration);
          if (!file) return fail(file.error());
          if (auto s = check_calibrations_apply(*file, rec, f->calibration); !s) return fail(s.error());
          if (mag) {
            if (auto s = check_calibrations_apply(*file, *mag, f->calibration); !s) return fail(s.error());
          }
          in.calibrations = std::move(*file);
        }
        if (f->imu && f->calibration.empty()) {
          const auto io = imu_options(files, f->gravity, f->still, f->mag, mag_fit);
          if (!io) return fail(io.error());
          if (auto cal = calibrate_imu(rec, *io, mag)) {
            in.calibrations[Sensor::accelerometer] = cal->accelerometer;
            in.calibrations[Sensor::gyroscope] = cal->gyroscope;
            if (cal->magnetometer) in.calibrations[Sensor::magnetometer] = *cal->magnetometer;
            in.calibrations.imu = imu_summary(rec, *cal);
          } else {
            // The report of a failed IMU calibration shows why: the reason, and the
            // recording with the still intervals that were found.
            for (auto& why : in.failures) why = "the IMU calibration failed: " + cli_words(cal.error());
          }
        }
        for (Sensor s : kAllSensors) {
          const io::Recording& r = s == Sensor::magnetometer && mag ? *mag : rec;
          if (!r.has(s) || in.calibrations[s] || !in.failures[s].empty()) continue;
          CalibrateOptions co;
          co.still = f->still;
          co.fit.reference = s == Sensor::accelerometer ? f->gravity : s == Sensor::magnetometer ? f->field : 0.0;
          co.fit.unit = s == Sensor::accelerometer ? accel_unit(f->gravity) : mag_fit.unit;
          co.magnetometer = *mag_options;
          auto run = calibrate(r, s, co);
          if (run) {
            in.calibrations[s] = run->calibration;
          } else {
            in.failures[s] = cli_words(run.error());
          }
        }
        // The angle between gravity and the field checks the magnetometer where both were
        // recorded together.
        if (auto& m = in.calibrations[Sensor::magnetometer]; m && !mag) {
          const auto& accel = in.calibrations[Sensor::accelerometer];
          add_gravity_field_angle(rec, *m, accel ? &*accel : nullptr);
        }
        const nlohmann::json data = report_data(in);
        if (f->output == "-" && !f->png.empty())
          return fail(Error{"--png photographs the report's file: give -o FILE"});
        const std::string html = html_page(data);
        if (auto s = io::write_file_atomically(f->output, html); !s) return fail(s.error());
        const auto ids = figure_ids(data);
        fmt::print(out_stream(), "report of {} written to {} ({} figures, {:.2f} MB)\n", source, f->output, ids.size(),
                   static_cast<double>(html.size()) / 1e6);
        for (const auto& item : data["summary"]) {
          fmt::print(out_stream(), "  {}: {}\n", item["sensor"].get<std::string>(), item["status"].get<std::string>());
        }
        if (!f->png.empty()) {
          if (auto s = write_pngs(f->output, ids, f->png); !s) return fail(s.error());
          fmt::print(out_stream(), "  {} figures written to {}/\n", ids.size(), f->png);
        }
        return kExitOk;
      }};
}

}  // namespace triax::cli
