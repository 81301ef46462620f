#include "cli_words.hpp"

#include <array>
#include <string_view>

namespace triax::cli {
namespace {

// The flag that sets each option the library's errors mention; the value named with it
// follows the flag ("--columns ax=2", "--rate HZ").
struct OptionFlag {
  std::string_view option;
  std::string_view flag;
};
constexpr std::array kFlags = {
    OptionFlag{"LoadOptions::columns", "--columns"},
    OptionFlag{"LoadOptions::primary", "--sensor"},
    OptionFlag{"LoadOptions::rate_hz", "--rate"},
    OptionFlag{"LoadOptions::time_unit", "--time-unit"},
    OptionFlag{"LoadOptions::skip_lines", "--skip-lines"},
    OptionFlag{"LoadOptions::stream", "--stream"},
    OptionFlag{"LoadOptions::instance", "--instance"},
    OptionFlag{"StaticOptions::min_static_s", "--min-static"},
    OptionFlag{"CalibrateOptions::method", "--method"},
    OptionFlag{"MagCalibratorOptions::model", "--model"},
    OptionFlag{"KnownTurnOptions::angle_deg", "--turn-angle"},
    OptionFlag{"ImuOptions::init_static_s", "--init-static"},
    OptionFlag{"ThermalOptions::order", "--order"},
    OptionFlag{"ThermalOptions::reference_temperature", "--reference-temperature"},
    OptionFlag{"ThermalSimulationOptions::rate_hz", "--rate"},
    OptionFlag{"ThermalSimulationOptions::duration_s", "--duration"},
    OptionFlag{"AllanOptions::max_factor", "--max-factor"},
    OptionFlag{"ExportOptions::instance", "--instance"},
    OptionFlag{"ExportOptions::raw_units[accelerometer]", "--accel-raw-unit"},
    OptionFlag{"ExportOptions::raw_units[gyroscope]", "--gyro-raw-unit"},
    OptionFlag{"ExportOptions::raw_units[magnetometer]", "--mag-raw-unit"},
};

// Mentions the command line says otherwise than "flag value".
std::string special_words(const OptionMention& m) {
  if (m.option == "MagCalibratorOptions::planar") {
    return m.value == "alone" ? "calibrate mag --model planar" : "--model planar";
  }
  if (m.option == "MagCalibratorOptions::fit.reference") return "--field (and --field-from-wmm)";
  if (m.option == "io::write_recording") {
    return "(this command rewrites text); write the stream as CSV first: triax convert " + m.value +
           " --stream NAME -o REC.csv";
  }
  return {};
}

}  // namespace

std::string flag_words(const OptionMention& mention) {
  if (std::string special = special_words(mention); !special.empty()) return special;
  for (const OptionFlag& f : kFlags) {
    if (f.option == mention.option) {
      std::string words(f.flag);
      if (!mention.value.empty()) words += " " + mention.value;
      return words;
    }
  }
  return {};
}

std::string cli_words(const Error& error) { return reworded(error, flag_words); }

std::string initial_source_words(const std::string& source) { return source == "given" ? "--init-static" : source; }

}  // namespace triax::cli
