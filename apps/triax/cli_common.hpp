// What every command shares: input flags, progress on a terminal, printing.
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "cli_words.hpp"
#include "output_streams.hpp"
#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/recording.hpp"
#include "triax/static/static_detector.hpp"

namespace triax::cli {

// Exit statuses: 0 success, 2 bad input or data that cannot be calibrated.
inline constexpr int kExitOk = 0;
inline constexpr int kExitInput = 2;

struct Command {
  CLI::App* app;
  std::function<int()> run;
};

struct InputFlags {
  std::string columns;
  std::size_t skip_lines = 0;
  double rate = 0.0;
  std::string time_unit = "s";
  std::string stream;  // a log's stream (ULog topic[instance])
  int instance = -1;
};
void add_input_flags(CLI::App* app, InputFlags& flags, bool with_instance = true);
Expected<io::LoadOptions> load_options(const InputFlags& flags, std::optional<Sensor> primary,
                                       std::vector<Sensor> required);
// "reading FILE: 42.0% (12 MB)" on a terminal, at most every 200 ms, cleared when it goes;
// nothing when stderr is not a terminal.
class ProgressLine {
 public:
  explicit ProgressLine(std::string path);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;
  io::ProgressCallback callback();

 private:
  std::string path_;
  std::chrono::steady_clock::time_point last_;
  bool shown_ = false;
};

// Loads with a progress line on a terminal.
Expected<io::Recording> load(const std::string& path, const io::LoadOptions& options);

// Loads what calibrating `sensor` needs: the magnetometer alone (every sample counts,
// time plays no part), else every sensor in the file (still detection uses them).
Expected<io::Recording> load_for(const std::string& path, const InputFlags& flags, Sensor sensor);

void add_static_flags(CLI::App* app, StaticOptions& options);

// The mean of a recording's finite temperatures, if it has any: the temperature a static
// calibration holds for (a thermal correction refers to it).
std::optional<double> mean_temperature(const io::Recording& rec);

// Prints "triax: error: ..." to stderr and returns kExitInput.
int fail(const Error& error);
void warn(const std::string& message);

// Refuses a CAL.json whose calibration of a sensor in `rec` gives a value beyond the largest
// double (finite numbers in the file can still overflow: b = 1e308 on data of the other sign).
Status check_calibrations_apply(const io::CalibrationFile& file, const io::Recording& rec, const std::string& path);

// The offset of the first byte that breaks UTF-8 in `text`, if any.
std::optional<std::size_t> first_invalid_utf8(std::string_view text);
// `text` with bytes outside printable ASCII as \xNN, for a message.
std::string printable(std::string_view text);
bool stderr_is_terminal();

std::string matrix_text(const Eigen::Matrix3d& m, int indent);
std::string vector_text(const Eigen::Vector3d& v);
std::string accel_unit(double gravity);

nlohmann::json intervals_json(const io::Recording& rec, const StaticDetection& det);

Command add_static_command(CLI::App& root);
Command add_calibrate_command(CLI::App& root);
Command add_apply_command(CLI::App& root);
Command add_evaluate_command(CLI::App& root);
Command add_compare_command(CLI::App& root);
Command add_simulate_command(CLI::App& root);
Command add_demo_command(CLI::App& root);
Command add_allan_command(CLI::App& root);
Command add_report_command(CLI::App& root);
Command add_inspect_command(CLI::App& root);
Command add_export_command(CLI::App& root);
Command add_convert_command(CLI::App& root);
Command add_live_command(CLI::App& root);

// The command line as typed, for the record (reports).
void set_command_line(std::string line);
const std::string& command_line();

}  // namespace triax::cli

#include "triax/compare/compare_methods.hpp"
#include "triax/quality/evaluate.hpp"

namespace triax::cli {
// The paper's Table 1 (accelerometer) or Table 2 (magnetometer) layout.
std::string comparison_text(const Comparison& cmp);
nlohmann::json comparison_json(const Comparison& cmp);
nlohmann::json figures_json(const Figures& f);
}  // namespace triax::cli
