#include "cli_common.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace triax::cli {

// A captured run's buffer has no descriptor: fileno is -1, never a terminal.
bool stderr_is_terminal() { return ::isatty(::fileno(err_stream())) == 1; }

namespace {
std::string& stored_command_line() {
  thread_local std::string line;  // per thread: commands run in process, one per thread
  return line;
}
}  // namespace

void set_command_line(std::string line) { stored_command_line() = std::move(line); }
const std::string& command_line() { return stored_command_line(); }

void add_input_flags(CLI::App* app, InputFlags& flags, bool with_instance) {
  app->add_option("--columns", flags.columns,
                  "Columns by 1-based number or header name, e.g. t=1,ax=2,ay=3,az=4 (default: from the header)");
  app->add_option("--skip-lines", flags.skip_lines, "Lines of preamble to skip before the header or data");
  app->add_option("--rate", flags.rate, "Sample rate in Hz when the file has no time column");
  app->add_option("--time-unit", flags.time_unit, "Unit of the time column: s, ms, us or ns")->capture_default_str();
  app->add_option("--stream", flags.stream,
                  "A log's stream, NAME or NAME[N] (see triax inspect; default: the fastest holding the sensors "
                  "needed)");
  if (with_instance) app->add_option("--instance", flags.instance, "The instance of --stream (default 0)");
}

Expected<io::LoadOptions> load_options(const InputFlags& flags, std::optional<Sensor> primary,
                                       std::vector<Sensor> required) {
  io::LoadOptions o;
  o.columns = flags.columns;
  o.skip_lines = flags.skip_lines;
  if (flags.rate < 0 || !std::isfinite(flags.rate))
    return Error{fmt::format("--rate {}: expected a rate > 0 Hz", flags.rate)};
  o.rate_hz = flags.rate;
  auto unit = io::time_unit_from_string(flags.time_unit);
  if (!unit) return Error{fmt::format("--time-unit {}: expected s, ms, us or ns", flags.time_unit)};
  o.time_unit = *unit;
  o.primary = primary;
  o.required = std::move(required);
  o.stream = flags.stream;
  if (flags.instance < -1) return Error{fmt::format("--instance {}: expected 0 or more", flags.instance)};
  o.instance = flags.instance;
  o.warning = [](const std::string& w) { warn(w); };
  return o;
}

ProgressLine::ProgressLine(std::string path) : path_(std::move(path)), last_(std::chrono::steady_clock::now()) {}

ProgressLine::~ProgressLine() {
  if (shown_) std::fprintf(err_stream(), "\r\033[K");
}

io::ProgressCallback ProgressLine::callback() {
  if (!stderr_is_terminal()) return {};
  return [this](std::uint64_t done, std::uint64_t total) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(200) && done < total) return;
    last_ = now;
    shown_ = true;
    const double pct = total > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0;
    std::fprintf(err_stream(), "\rreading %s: %5.1f%% (%.0f MB)", path_.c_str(), pct, static_cast<double>(done) / 1e6);
    std::fflush(err_stream());
  };
}

Expected<io::Recording> load(const std::string& path, const io::LoadOptions& options) {
  io::LoadOptions o = options;
  ProgressLine line(path);
  o.progress = line.callback();
  return io::load_recording(path, o);
}

Expected<io::Recording> load_for(const std::string& path, const InputFlags& flags, Sensor sensor) {
  auto options = load_options(flags, sensor, {sensor});
  if (!options) return options.error();
  if (sensor == Sensor::magnetometer) {
    options->only_required = true;
    options->read_time = false;
  }
  return load(path, *options);
}

std::optional<double> mean_temperature(const io::Recording& rec) {
  double sum = 0.0;
  std::size_t n = 0;
  for (double T : rec.temperature) {
    if (std::isfinite(T)) {
      sum += T;
      ++n;
    }
  }
  if (n == 0) return std::nullopt;
  return sum / static_cast<double>(n);
}

void add_static_flags(CLI::App* app, StaticOptions& o) {
  app->add_option("--min-static", o.min_static_s, "Shortest still interval kept, in seconds")->capture_default_str();
  app->add_option("--static-window", o.window_s, "Moving-variance window, in seconds")->capture_default_str();
  app->add_option("--static-threshold", o.threshold_factor,
                  "Still when the windowed variance is below this many "
                  "times the noise variance")
      ->capture_default_str();
  app->add_flag("--gyro-static", o.use_gyro,
                "Require a still gyroscope as well as a still accelerometer (default: the accelerometer decides)");
}

int fail(const Error& error) {
  std::fprintf(err_stream(), "triax: error: %s\n", cli_words(error).c_str());
  return kExitInput;
}

void warn(const std::string& message) { std::fprintf(err_stream(), "triax: warning: %s\n", message.c_str()); }

std::string matrix_text(const Eigen::Matrix3d& m, int indent) {
  std::string out;
  for (int r = 0; r < 3; ++r) {
    out += fmt::format("{:{}}[{:12.6g} {:12.6g} {:12.6g}]\n", "", indent, m(r, 0), m(r, 1), m(r, 2));
  }
  return out;
}

std::string vector_text(const Eigen::Vector3d& v) { return fmt::format("[{:.6g}, {:.6g}, {:.6g}]", v[0], v[1], v[2]); }

std::string accel_unit(double gravity) {
  if (gravity == 1.0) return "g";
  if (gravity > 9.7 && gravity < 9.9) return "m/s^2";  // standard or local gravity
  return fmt::format("units of gravity = {}", gravity);
}

nlohmann::json intervals_json(const io::Recording& rec, const StaticDetection& det) {
  nlohmann::json list = nlohmann::json::array();
  for (const auto& iv : det.intervals) {
    nlohmann::json j;
    j["start_s"] = rec.time_s(iv.begin);
    j["end_s"] = rec.time_s(iv.end - 1);
    j["begin_sample"] = iv.begin;
    j["end_sample"] = iv.end;
    j["samples"] = iv.size();
    for (Sensor s : kAllSensors) {
      const auto& m = iv.mean[s];
      if (m) j["mean"][std::string(to_string(s))] = {(*m)[0], (*m)[1], (*m)[2]};
    }
    list.push_back(j);
  }
  return list;
}

Status check_calibrations_apply(const io::CalibrationFile& file, const io::Recording& rec, const std::string& path) {
  for (Sensor s : kAllSensors) {
    if (!file[s] || !rec.has(s)) continue;
    const Calibration& cal = *file[s];
    const Eigen::Matrix3Xd& x = rec[s];
    for (Eigen::Index i = 0; i < x.cols(); ++i) {
      const Eigen::Vector3d y = cal.apply(x.col(i));
      if (!y.allFinite() || !std::isfinite(y.norm())) {
        return Error{
            fmt::format("{}: the {} calibration applied to {} (row {}: {}, {}, {}) gives a value beyond the "
                        "largest double: it is not a calibration of this recording",
                        path, to_string(s), rec.path, i + 1, x(0, i), x(1, i), x(2, i))};
      }
    }
  }
  return Ok{};
}

std::optional<std::size_t> first_invalid_utf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t length = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (length == 0 || i + length > text.size()) return i;
    for (std::size_t k = 1; k < length; ++k) {
      if ((static_cast<unsigned char>(text[i + k]) >> 6) != 0x2) return i;
    }
    // Overlong forms and surrogates are no UTF-8 either.
    const auto c1 = static_cast<unsigned char>(length > 1 ? text[i + 1] : 0);
    if ((length == 2 && c < 0xC2) || (length == 3 && c == 0xE0 && c1 < 0xA0) ||
        (length == 3 && c == 0xED && c1 >= 0xA0) || (length == 4 && c == 0xF0 && c1 < 0x90) ||
        (length == 4 && (c > 0xF4 || (c == 0xF4 && c1 >= 0x90)))) {
      return i;
    }
    i += length;
  }
  return std::nullopt;
}

std::string printable(std::string_view text) {
  std::string out;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    out += c >= 0x20 && c < 0x7F ? std::string(1, ch) : fmt::format("\\x{:02x}", c);
  }
  return out;
}

}  // namespace triax::cli
