// Library errors in Python's words: the keyword arguments of this module where the library
// names the option they set (LoadOptions::rate_hz is rate=, MagCalibratorOptions::model is
// model=), so that a Python user reads what they can pass.
#include <array>
#include <string_view>

#include "binding.hpp"

namespace triax::python {
namespace {

struct OptionKeyword {
  std::string_view option;
  std::string_view keyword;
  bool quoted;  // a string value, written as Python writes it
};
constexpr std::array kKeywords = {
    OptionKeyword{"LoadOptions::columns", "columns", true},
    OptionKeyword{"LoadOptions::primary", "sensor", true},
    OptionKeyword{"LoadOptions::rate_hz", "rate", false},
    OptionKeyword{"LoadOptions::time_unit", "time_unit", true},
    OptionKeyword{"LoadOptions::skip_lines", "skip_lines", false},
    OptionKeyword{"LoadOptions::stream", "stream", true},
    OptionKeyword{"LoadOptions::instance", "instance", false},
    OptionKeyword{"StaticOptions::min_static_s", "min_static", false},
    OptionKeyword{"CalibrateOptions::method", "method", true},
    OptionKeyword{"MagCalibratorOptions::model", "model", true},
    OptionKeyword{"ImuOptions::init_static_s", "init_static", false},
    OptionKeyword{"ThermalOptions::order", "order", false},
    OptionKeyword{"ThermalOptions::reference_temperature", "reference_temperature", false},
    OptionKeyword{"AllanOptions::max_factor", "max_factor", false},
};

std::string keyword_words(const OptionMention& m) {
  if (m.option == "MagCalibratorOptions::planar") {
    return m.value == "alone" ? "calibrate_mag(..., model=\"planar\")" : "model=\"planar\"";
  }
  if (m.option == "MagCalibratorOptions::fit.reference") return "field=";
  for (const OptionKeyword& k : kKeywords) {
    if (k.option != m.option) continue;
    std::string words = std::string(k.keyword) + "=";
    // A placeholder ("HZ", "SECONDS") says what to give; a value is written as Python would.
    const bool placeholder =
        !m.value.empty() && m.value.find_first_of("abcdefghijklmnopqrstuvwxyz") == std::string::npos;
    if (m.value.empty() || placeholder || !k.quoted) return words + m.value;
    return words + "\"" + m.value + "\"";
  }
  return {};
}

}  // namespace

std::string python_words(const Error& error) { return reworded(error, keyword_words); }

}  // namespace triax::python
