#include "flag_scope.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string>
#include <vector>

namespace triax::cli {
namespace {

struct Scope {
  std::string_view name;  // a flag ("--gravity") or an option group ("IMU (calibrate imu)")
  std::vector<std::string_view> sensors;
  std::string_view where = {};  // where it applies, when more than its sensors say
};

// Flags and groups not listed apply to every sensor (the input, still and export flags).
const Scope kScopes[] = {
    {"Magnetometer (auto and ml)", {"mag", "imu"}},
    {"IMU (calibrate imu)", {"imu"}},
    {"Thermal (calibrate thermal)", {"thermal"}},
    {"--method", {"accel", "gyro", "mag"}},
    {"--gravity", {"accel", "imu"}},
    {"--field", {"mag", "imu"}},
    {"--field-unit", {"mag", "imu"}},
    {"--field-from-wmm", {"mag", "imu"}},
    {"--no-center", {"accel", "mag"}},
    {"--max-iterations", {"accel", "mag", "imu"}},
    {"--gyro-unit", {"gyro", "imu"}},
    {"--turn-angle", {"gyro", "imu"}},
    {"--turn-angle-std", {"gyro", "imu"}},
    {"--sections", {"gyro"}, "calibrate gyro --turn-angle"},
    {"--sections-column", {"gyro"}, "calibrate gyro --turn-angle"},
    {"--turn-axes", {"gyro"}, "calibrate gyro --turn-angle"},
};

// "calibrate mag or imu", "calibrate accel, gyro or mag".
std::string where(const Scope& s) {
  if (!s.where.empty()) return std::string(s.where);
  std::string out = "calibrate";
  for (std::size_t k = 0; k < s.sensors.size(); ++k) {
    out += k == 0 ? " " : k + 1 == s.sensors.size() ? " or " : ", ";
    out += s.sensors[k];
  }
  return out;
}

}  // namespace

Status check_flags_apply(const CLI::App& app, std::string_view sensor) {
  for (const CLI::Option* option : app.get_options()) {
    if (option->count() == 0 || option->get_lnames().empty()) continue;
    const std::string flag = "--" + option->get_lnames().front();
    for (const Scope& s : kScopes) {
      if (s.name != flag && s.name != option->get_group()) continue;
      if (std::find(s.sensors.begin(), s.sensors.end(), sensor) == s.sensors.end()) {
        return Error{fmt::format("{} applies to {}", flag, where(s))};
      }
    }
  }
  return Ok{};
}

}  // namespace triax::cli
