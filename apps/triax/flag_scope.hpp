// Which of `triax calibrate`'s flags apply to which sensor: a flag given for a sensor it does
// not apply to is refused, naming where it belongs, rather than silently ignored.
#pragma once

#include <CLI/CLI.hpp>
#include <string_view>

#include "triax/core/expected.hpp"

namespace triax::cli {

// `sensor` as typed: accel, gyro, mag, imu or thermal.
Status check_flags_apply(const CLI::App& app, std::string_view sensor);

}  // namespace triax::cli
