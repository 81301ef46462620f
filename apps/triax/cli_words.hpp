// How the command line says what the library says: its flags where the library names its
// options. The library's errors mention an option (MagCalibratorOptions::model = planar,
// LoadOptions::rate_hz asked for as HZ); here each becomes the flag that sets it
// (--model planar, --rate HZ), so that the words a user reads are the ones they can type.
#pragma once

#include <string>

#include "triax/core/error.hpp"

namespace triax::cli {

// The flag (and value) for a library option mentioned in an error; empty for an option no
// flag sets, which then keeps the library's words.
std::string flag_words(const OptionMention& mention);

// `error`'s message with every option it mentions said as its flag.
std::string cli_words(const Error& error);

// An IMU fit's initial still period as the summary and the report say where it came from:
// "detected" or "--init-static" (the library's "given").
std::string initial_source_words(const std::string& source);

}  // namespace triax::cli
