// triax live [--input SERIAL|FIFO|FILE|-] -o CAL.json: the magnetometer calibrated while the
// device is turned, with the sphere filling on screen, what is still lacking and where to
// turn next; it stops when the data determine the model (--until-determined), when the
// stream ends or stops, or on Ctrl-C, and writes the same CAL.json as `triax calibrate mag`
// on the samples received (saved with --save).
#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <future>
#include <memory>

#include "calibration_summary.hpp"
#include "cli_common.hpp"
#include "export_step.hpp"
#include "line_source.hpp"
#include "live_page.hpp"
#include "live_sensor.hpp"
#include "live_server.hpp"
#include "live_view.hpp"
#include "mag_flags.hpp"
#include "triax/fit/mag_determination.hpp"
#include "triax/io/atomic_file.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/text_rows.hpp"

namespace triax::cli {
namespace {

// Exit status when --until-determined was asked and the stream ended first (CAL.json is
// still written with the best fit so far).
constexpr int kExitNotDetermined = 3;

struct LiveFlags {
  std::string input = "-";
  int baud = 115200;
  std::string output;
  std::string sensor = "mag";
  std::string format = "auto";
  InputFlags in;  // --columns, and the accelerometer's --rate and --time-unit
  bool until_determined = false;
  double timeout_s = 10.0;
  std::string save;
  double field = 0.0;
  std::string field_unit;
  std::vector<std::string> wmm;
  std::size_t refit_every = 2000;
  DeterminationLimits limits;
  bool quiet = false;
  int serve = -1;  // the port of the served page; -1: none
  MagFlags mag;
  double gravity = 1.0;  // the accelerometer's
  StaticOptions still;
  ExportFlags exported;
};

// Ctrl-C (and SIGTERM) end the session with the best fit so far; the previous handlers
// come back when it ends.
std::atomic<bool> g_interrupted{false};
extern "C" void on_interrupt(int) { g_interrupted = true; }

class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupted = false;
    struct sigaction sa {};
    sa.sa_handler = on_interrupt;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;  // no SA_RESTART: a wait for input ends at once
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~InterruptGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

// The samples received, as a CSV `triax calibrate` reads back to the same doubles (the
// fields' text as it came, under the names triax reads), written whole at the end.
class SavedSamples {
 public:
  explicit SavedSamples(const std::string& path) : file_(path), on_(!path.empty()) {}
  Status open() {
    if (!on_) return Ok{};
    return file_.open();
  }
  Status add(const io::TextRowReader& rows) {
    if (!on_) return Ok{};
    if (!header_) {
      pending_ = fmt::format("{}\n", fmt::join(rows.field_names(), ","));
      header_ = true;
    }
    const auto& fields = rows.row_fields();
    for (std::size_t k = 0; k < fields.size(); ++k) pending_.append(k > 0 ? "," : "").append(fields[k]);
    pending_ += '\n';
    if (pending_.size() < (1 << 16)) return Ok{};
    return flush();
  }
  Status commit() {
    if (!on_) return Ok{};
    if (auto s = flush(); !s) return s;
    return file_.commit();
  }

 private:
  Status flush() {
    auto s = file_.write(pending_);
    pending_.clear();
    return s;
  }
  io::AtomicFile file_;
  bool on_;
  bool header_ = false;
  std::string pending_;
};

enum class End { determined, stream_ended, stream_stopped, interrupted };

std::string end_text(End end, const LiveFlags& f, const std::string& source) {
  switch (end) {
    case End::determined:
      return "the model is determined";
    case End::stream_ended:
      return fmt::format("{} ended", source);
    case End::stream_stopped:
      return fmt::format("nothing from {} for {:g} s: the stream stopped", source, f.timeout_s);
    case End::interrupted:
      return "interrupted";
  }
  return "";
}

constexpr const char* kAccelGroup = "Accelerometer (live --sensor accel or imu)";
constexpr const char* kMagGroup = "Magnetometer (auto and ml)";
constexpr const char* kImuGroup = "IMU (live --sensor imu)";

Status check_flags(const LiveFlags& f, const CLI::App& app) {
  if (f.sensor != "mag" && f.sensor != "accel" && f.sensor != "imu") {
    return Error{fmt::format("--sensor {}: expected mag, accel or imu", f.sensor)};
  }
  // Each sensor's own flags: given for another, they are refused rather than ignored.
  for (const CLI::Option* option : app.get_options()) {
    if (option->count() == 0) continue;
    const std::string& group = option->get_group();
    const std::string flag = "--" + option->get_lnames().front();
    if (group == kMagGroup && f.sensor != "mag") return Error{flag + " applies to live --sensor mag"};
    if (group == kAccelGroup && f.sensor == "mag") return Error{flag + " applies to live --sensor accel or imu"};
    if (group == kImuGroup && f.sensor != "imu") return Error{flag + " applies to live --sensor imu"};
  }
  if (f.output.empty()) return Error{"live: -o CAL.json is required"};
  if (!(f.timeout_s > 0) || !std::isfinite(f.timeout_s)) {
    return Error{fmt::format("--timeout {}: expected seconds > 0", f.timeout_s)};
  }
  if (f.refit_every < 1) return Error{"--refit-every 0: expected >= 1 samples"};
  if (f.mag.model == "planar") {
    return Error{
        "--model planar: live calibration covers the sphere; record the turn and run triax calibrate mag --model "
        "planar"};
  }
  if (!(f.gravity > 0) || !std::isfinite(f.gravity)) {
    return Error{fmt::format("--gravity {}: expected a value > 0", f.gravity)};
  }
  return Ok{};
}

// The sensor's side of the session, from the flags.
Expected<std::unique_ptr<LiveSensor>> live_sensor(const LiveFlags& f, const std::string& name) {
  if (f.sensor == "imu") {
    LiveImuSetup setup;
    setup.name = name;
    ImuRequest& r = setup.request;
    r.in = f.in;
    r.still = f.still;
    r.gravity = f.gravity;
    r.output = f.output;
    r.exported = f.exported;
    auto options = imu_options(r.imu, r.gravity, r.still, r.mag, r.mag_fit);
    if (!options) return options.error();
    setup.options = *options;
    auto load = load_options(f.in, std::nullopt, {Sensor::accelerometer, Sensor::gyroscope});
    if (!load) return load.error();
    setup.time_unit = load->time_unit;
    setup.rate_hz = load->rate_hz;
    setup.limits = f.limits;
    return live_imu(setup);
  }
  if (f.sensor == "accel") {
    LiveAccelSetup setup;
    setup.name = name;
    setup.calibrate.still = f.still;
    setup.calibrate.fit.reference = f.gravity;
    setup.calibrate.fit.unit = accel_unit(f.gravity);
    if (auto s = setup.calibrate.validate(); !s) return s.error();
    auto load = load_options(f.in, Sensor::accelerometer, {Sensor::accelerometer});
    if (!load) return load.error();
    setup.time_unit = load->time_unit;
    setup.rate_hz = load->rate_hz;
    setup.raw_unit = f.exported.raw_units[Sensor::accelerometer];
    setup.limits = f.limits;
    return live_accelerometer(setup);
  }
  auto field = choose_field(f.field, f.field_unit, f.wmm);
  if (!field) return field.error();
  LiveMagSetup setup;
  setup.name = name;
  setup.field_source = field->source;
  setup.fit.reference = field->strength;
  setup.fit.unit = field->unit;
  auto options = mag_options(f.mag, setup.fit);
  if (!options) return options.error();
  setup.options = *options;
  setup.raw_unit = f.exported.raw_units[Sensor::magnetometer];
  setup.limits = f.limits;
  return live_magnetometer(setup);
}

int run_live(LiveFlags& f, const CLI::App& app) {
  if (auto s = check_flags(f, app); !s) return fail(s.error());
  if (auto s = f.limits.validate(); !s) return fail(s.error());
  const auto delimiter = io::delimiter_from_format(f.format);
  if (!delimiter) return fail(delimiter.error().prefixed("--format "));
  auto source = LineSource::open(f.input, f.baud);
  if (!source) return fail(source.error());
  const std::string name = (*source)->name();
  auto made = live_sensor(f, name);
  if (!made) return fail(made.error());
  LiveSensor& sensor = **made;
  SavedSamples saved(f.save);
  if (auto s = saved.open(); !s) return fail(s.error());

  std::unique_ptr<LiveServer> server;
  if (f.serve >= 0) {
    auto started = LiveServer::start(f.serve, live_page());
    if (!started) return fail(started.error());
    server = std::move(*started);
    fmt::print(err_stream(), "live: serving http://127.0.0.1:{}/\n", server->port());
    std::fflush(err_stream());
  }
  auto last_push = std::chrono::steady_clock::now();
  InterruptGuard interrupts;
  io::TextRowOptions row_options = sensor.row_options(f.in.columns);
  row_options.delimiter = *delimiter;
  if (auto s = row_options.validate(); !s) return fail(s.error());
  io::TextRowReader reader(row_options);
  LiveView view(err_stream(), stderr_is_terminal());
  LiveState state;
  state.source = name;
  const auto start = std::chrono::steady_clock::now();
  auto last_line = start;
  auto last_refit = start;
  // The whole fit runs on a copy beside the reading, which goes on.
  std::future<LiveFit> pending;
  std::size_t pending_seen = 0, fitted_seen = 0;
  std::string line;
  End end = End::stream_ended;
  while (true) {
    const auto got = (*source)->next(line, std::chrono::milliseconds(100));
    const auto now = std::chrono::steady_clock::now();
    if (got == LineSource::Got::line) {
      last_line = now;
      const auto outcome = reader.feed(line);
      if (outcome == io::LineOutcome::row) {
        if (auto s = sensor.add(reader); !s) return fail(s.error());
        if (auto s = saved.add(reader); !s) return fail(s.error());
      } else if (outcome == io::LineOutcome::passed_over && !reader.reason().empty()) {
        state.last_passed_over = cli_words(reader.why());
        // Before any format: a stream that never names the sensor's columns is refused.
        if (!reader.has_format() && reader.passed_over() >= 100) {
          return fail(
              reader.why().prefixed(fmt::format("{}: no line among the first {} names the {}'s columns; the "
                                                "last: ",
                                                name, reader.lines(), to_string(sensor.sensor()))));
        }
      }
    } else if (got == LineSource::Got::end) {
      end = End::stream_ended;
      break;
    }
    if (g_interrupted) {
      end = End::interrupted;
      break;
    }
    if (now - last_line > std::chrono::duration<double>(f.timeout_s)) {
      end = End::stream_stopped;
      break;
    }
    bool judged = false;
    if (pending.valid() && pending.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      const LiveFit fit = pending.get();
      fitted_seen = pending_seen;
      state.judgement = sensor.judge(fit);
      state.run = fit.run;
      judged = true;
    }
    const bool done = f.until_determined && judged && state.judgement->determined;
    const std::size_t fresh = sensor.seen() - fitted_seen;
    if (!done && !pending.valid() && fresh > 0 &&
        (fresh >= f.refit_every || (now - last_refit > std::chrono::seconds(1) && sensor.seen() >= 100))) {
      last_refit = now;
      pending_seen = sensor.seen();
      pending = sensor.start_fit();
    }
    const bool show = !f.quiet && view.due(judged);
    const bool push = server && (judged || now - last_push > std::chrono::milliseconds(250));
    if (show || push) {
      state.samples = sensor.seen();
      state.passed_over = reader.passed_over();
      state.seconds = std::chrono::duration<double>(now - start).count();
      sensor.describe(state, push);
    }
    if (show) view.show(state, judged);
    if (push) {
      last_push = now;
      server->publish(live_state_json(state));
    }
    if (done) {
      end = End::determined;
      break;
    }
  }
  if (pending.valid()) sensor.judge(pending.get());  // one more fit to judge the last against
  view.close();

  // The final fit, on every sample received: the one `calibrate` gives on the saved file.
  const std::string input = f.save.empty() ? name : f.save;
  auto result = sensor.finish(input);
  if (auto s = saved.commit(); !s) return fail(s.error());
  fmt::print(err_stream(), "live: {}: {} samples, {} line{} passed over{}\n", end_text(end, f, name), sensor.seen(),
             reader.passed_over(), reader.passed_over() == 1 ? "" : "s",
             reader.passed_over() > 0 ? fmt::format(" (the last: {})", state.last_passed_over) : "");
  if (!result) return fail(result.error());
  if (auto s = io::write_calibration(f.output, result->file); !s) return fail(s.error());
  result->print_summary();
  const Determination& final_judgement = result->judgement;
  if (final_judgement.determined) {
    fmt::print(out_stream(), "  determined\n");
  } else {
    for (const auto& l : final_judgement.lacking) fmt::print(out_stream(), "  not determined: {}\n", cli_words(l));
    if (!final_judgement.advice.empty()) fmt::print(out_stream(), "  still missing: {}\n", final_judgement.advice);
  }
  fmt::print(out_stream(), "  written to {}\n", f.output);
  if (!f.exported.target.empty()) {
    // The export measures what it drops on the saved samples; a stream is not a file to read again.
    if (f.save.empty()) result->recording = {};
    if (int status = run_export(result->file, f.exported, result->recording, f.output); status != kExitOk) {
      return status;
    }
  }
  return f.until_determined && end != End::determined ? kExitNotDetermined : kExitOk;
}

}  // namespace

Command add_live_command(CLI::App& root) {
  auto f = std::make_shared<LiveFlags>();
  CLI::App* app = root.add_subcommand("live", "Calibrate while the device is turned, from a stream");
  app->footer(
      "Reads lines as they arrive (any format triax calibrate reads, with or without a header), shows the sphere "
      "filling (the magnetometer's field directions, or the still poses' gravity) and what to do next, and writes the "
      "same CAL.json as triax calibrate mag, accel or imu on the samples received.\n"
      "Example: triax live --input /dev/ttyUSB0 --baud 115200 -o cal.json --until-determined --save rec.csv\n"
      "         my_logger | triax live -o cal.json --columns mx=5,my=6,mz=7\n"
      "         triax live --sensor imu --input /dev/ttyACM0 --gravity 9.80665 -o imu.json --until-determined\n"
      "Exit status: 0 written; 2 bad input or no calibration; 3 written, but --until-determined was not reached.");
  app->add_option("--input", f->input, "A serial device, a FIFO, a file being written, or - (standard input)")
      ->capture_default_str();
  app->add_option("--baud", f->baud, "Serial devices: the baud rate")->capture_default_str();
  app->add_option("-o,--output", f->output, "Write the calibration here (atomically, at the end)")->required();
  app->add_option("--sensor", f->sensor, "mag, accel, or imu (the accelerometer and the gyroscope together)")
      ->capture_default_str();
  app->add_option("--format", f->format,
                  "The lines' delimiter: auto (found from the first line naming the columns), csv, semicolon, tsv "
                  "or whitespace")
      ->capture_default_str();
  app->add_option("--columns", f->in.columns,
                  "Name the columns: mx=N,my=N,mz=N, or t=N,ax=N,ay=N,az=N (1-based numbers or header names)");
  app->add_flag(
      "--until-determined", f->until_determined,
      "Stop once the model is determined: covered (the sphere, or every face up), within the heading-, tilt- or "
      "rate-error limit, and no longer moving");
  app->add_option("--timeout", f->timeout_s, "End when nothing arrives for this long, s")->capture_default_str();
  app->add_option("--save", f->save, "Save the samples received here (CSV), for triax calibrate");
  app->add_option("--field", f->field, "Field strength in the output unit (default: estimated from the fit)")
      ->group(kMagGroup);
  app->add_option("--field-unit", f->field_unit, "Unit of --field (uT, nT, mT, T, G, mG)")->group(kMagGroup);
  app->add_option("--field-from-wmm", f->wmm, "LAT LON ALT DATE: the field strength from the World Magnetic Model")
      ->expected(4)
      ->group(kMagGroup);
  app->add_option("--refit-every", f->refit_every, "Refit after at most this many new samples (and each second)")
      ->capture_default_str();
  app->add_option("--min-coverage", f->limits.coverage, "Determined: at least this share of the sphere covered")
      ->capture_default_str()
      ->group(kMagGroup);
  app->add_option("--max-heading-error", f->limits.heading_error_deg,
                  "Determined: the predicted heading error (worst case, 1 sigma) at most this, deg")
      ->capture_default_str()
      ->group(kMagGroup);
  app->add_option("--settle", f->limits.settle_ratio,
                  "Determined: the offset's move since the fit on at most --settle-share of the samples (the poses, "
                  "for the accelerometer), at most this many times what the noise explains")
      ->capture_default_str();
  app->add_option("--settle-share", f->limits.settle_share, "The share of the samples --settle compares against")
      ->capture_default_str();
  app->add_flag("--quiet", f->quiet, "No live view or progress lines");
  app->add_option("--serve", f->serve,
                  "Also serve the live view as a page on http://127.0.0.1:PORT/ (0: a free port, printed)");
  add_mag_flags(app, f->mag);
  app->add_option("--gravity", f->gravity, "Gravity in the output unit: 1 for g, 9.80665 for m/s^2")
      ->capture_default_str()
      ->group(kAccelGroup);
  app->add_option("--rate", f->in.rate, "Sample rate in Hz when the rows have no time column")->group(kAccelGroup);
  app->add_option("--time-unit", f->in.time_unit, "Unit of the time column: s, ms, us or ns")
      ->capture_default_str()
      ->group(kAccelGroup);
  app->add_option("--max-rate-error", f->limits.rate_error,
                  "Determined: the gyroscope's predicted rate error (worst axis, 1 sigma) at most this, relative")
      ->capture_default_str()
      ->group(kImuGroup);
  app->add_option("--max-tilt-error", f->limits.tilt_error_deg,
                  "Determined: the predicted tilt error (worst case over the six faces, 1 sigma) at most this, deg")
      ->capture_default_str()
      ->group(kAccelGroup);
  add_static_flags(app, f->still);
  for (const char* flag : {"--min-static", "--static-window", "--static-threshold", "--gyro-static"}) {
    app->get_option(flag)->group(kAccelGroup);
  }
  app->add_option("--export", f->exported.target, "Also write the calibration for ardupilot or px4 (see triax export)");
  app->add_option("--export-file", f->exported.output, "The --export file (default: standard output)");
  add_export_flags(app, f->exported, "--export-instance");
  return {app, [f, app]() -> int { return run_live(*f, *app); }};
}

}  // namespace triax::cli
