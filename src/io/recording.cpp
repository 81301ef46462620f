#include "triax/io/recording.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "huge_pages.hpp"
#include "interleave_xyz.hpp"
#include "triax/io/log_file.hpp"

namespace triax::io {
namespace {

// "Acc_X [m/s^2]" -> "accx": lower case, no unit, no separators.
std::string normalise_name(std::string_view name) {
  std::string out;
  int depth = 0;
  for (char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '[' || c == '(') ++depth;
    if (c == ']' || c == ')') {
      depth = std::max(0, depth - 1);
      continue;
    }
    if (depth > 0) continue;
    if (std::isalnum(c)) out += static_cast<char>(std::tolower(c));
  }
  return out;
}

const std::vector<std::string>& stems(Sensor s) {
  static const std::vector<std::string> accel = {"a", "acc", "accel", "accelerometer", "acceleration"};
  static const std::vector<std::string> gyro = {"g", "gyr", "gyro", "gyroscope", "w", "omega"};
  static const std::vector<std::string> mag = {"m", "mag", "magn", "magnetometer", "h"};
  switch (s) {
    case Sensor::accelerometer:
      return accel;
    case Sensor::gyroscope:
      return gyro;
    case Sensor::magnetometer:
      return mag;
  }
  return accel;
}

const std::vector<std::string> kTimeNames = {"t", "time", "timestamp", "ts", "times", "sec", "seconds"};
// Normalised: "temp_c" is "tempc", "IMU temp [C]" is "imutemp".
const std::vector<std::string> kTemperatureNames = {"temp",    "temperature", "tempc",   "temperaturec", "timu",
                                                    "imutemp", "tempimu",     "dietemp", "sensortemp"};

std::optional<int> find_name(const std::vector<std::string>& normalised, const std::string& wanted) {
  for (std::size_t c = 0; c < normalised.size(); ++c) {
    if (normalised[c] == wanted) return static_cast<int>(c);
  }
  return std::nullopt;
}

std::optional<std::array<int, 3>> find_axes(const std::vector<std::string>& normalised,
                                            const std::vector<std::string>& names) {
  for (const std::string& stem : names) {
    std::array<int, 3> cols{};
    bool all = true;
    for (int k = 0; k < 3; ++k) {
      const auto c = find_name(normalised, stem + static_cast<char>('x' + k));
      if (!c) {
        all = false;
        break;
      }
      cols[static_cast<std::size_t>(k)] = *c;
    }
    if (all) return cols;
  }
  return std::nullopt;
}

// "LoadOptions::columns = ITEM: WHAT" (the option alone where no one item is at fault).
Error spec_error(std::string item, std::string what) {
  return refused_option("LoadOptions::columns", std::move(item), std::move(what));
}

// Keys of the explicit spec: t, ax..az, gx..gz, mx..mz.
Expected<int> parse_spec_value(const TextFormat& format, std::string_view key, std::string_view value) {
  int number = 0;
  const auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), number);
  if (ec == std::errc() && ptr == value.data() + value.size()) {
    if (number < 1 || static_cast<std::size_t>(number) > format.names.size()) {
      return spec_error(fmt::format("{}={}", key, value),
                        fmt::format("the file has columns 1..{}", format.names.size()));
    }
    return number - 1;
  }
  for (std::size_t c = 0; c < format.names.size(); ++c) {
    if (format.names[c] == value) return static_cast<int>(c);
  }
  return spec_error(fmt::format("{}={}", key, value), fmt::format("expected a 1-based column number or a header "
                                                                  "name ({})",
                                                                  fmt::join(format.names, ", ")));
}

Status apply_spec(const TextFormat& format, const std::string& spec, ColumnMap& map) {
  PerSensor<std::array<std::optional<int>, 3>> axes;
  std::size_t pos = 0;
  while (pos < spec.size()) {
    std::size_t comma = spec.find(',', pos);
    if (comma == std::string::npos) comma = spec.size();
    const std::string_view item(spec.data() + pos, comma - pos);
    pos = comma + 1;
    if (item.empty()) continue;
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) {
      return spec_error({}, fmt::format("found \"{}\", expected KEY=COLUMN such as ax=2", item));
    }
    const std::string_view key = item.substr(0, eq);
    auto column = parse_spec_value(format, key, item.substr(eq + 1));
    if (!column) return column.error();
    if (key == "t" || key == "time") {
      map.time = *column;
      continue;
    }
    if (key == "temp" || key == "temperature") {
      map.temperature = *column;
      continue;
    }
    bool known = false;
    if (key.size() == 2 && key[1] >= 'x' && key[1] <= 'z') {
      for (Sensor s : kAllSensors) {
        if (key[0] == column_prefix(s)) {
          axes[s][static_cast<std::size_t>(key[1] - 'x')] = *column;
          known = true;
        }
      }
    }
    if (!known) {
      return spec_error({},
                        fmt::format("unknown key \"{}\", expected t, ax, ay, az, gx, gy, gz, mx, my, mz or temp", key));
    }
  }
  for (Sensor s : kAllSensors) {
    const auto& a = axes[s];
    const int given = (a[0] ? 1 : 0) + (a[1] ? 1 : 0) + (a[2] ? 1 : 0);
    if (given == 0) continue;
    if (given != 3) {
      const char p = column_prefix(s);
      return spec_error({}, fmt::format("give all three of {0}x, {0}y, {0}z for the {1}", p, to_string(s)));
    }
    for (int i = 0; i < 3; ++i) {
      for (int j = i + 1; j < 3; ++j) {
        if (*a[static_cast<std::size_t>(i)] == *a[static_cast<std::size_t>(j)]) {
          const char p = column_prefix(s);
          return spec_error({}, fmt::format("{0}{1} and {0}{2} are both column {3}: each axis needs its own", p,
                                            static_cast<char>('x' + i), static_cast<char>('x' + j),
                                            *a[static_cast<std::size_t>(i)] + 1));
        }
      }
    }
    map[s] = std::array<int, 3>{*a[0], *a[1], *a[2]};
  }
  return Ok{};
}

}  // namespace

std::optional<TimeUnit> time_unit_from_string(std::string_view name) {
  if (name == "s") return TimeUnit::s;
  if (name == "ms") return TimeUnit::ms;
  if (name == "us") return TimeUnit::us;
  if (name == "ns") return TimeUnit::ns;
  return std::nullopt;
}

Expected<ColumnMap> resolve_columns(const TextFormat& format, const std::string& explicit_spec,
                                    std::optional<Sensor> primary) {
  std::vector<std::string> normalised;
  for (const auto& n : format.names) normalised.push_back(normalise_name(n));
  ColumnMap map;
  for (const auto& name : kTimeNames) {
    if (auto c = find_name(normalised, name)) {
      map.time = *c;
      break;
    }
  }
  for (const auto& name : kTemperatureNames) {
    if (auto c = find_name(normalised, name)) {
      map.temperature = *c;
      break;
    }
  }
  for (Sensor s : kAllSensors) map[s] = find_axes(normalised, stems(s));
  if (primary && !map[*primary]) {
    map[*primary] = find_axes(normalised, {""});  // plain x, y, z
  }
  if (!explicit_spec.empty()) {
    if (auto s = apply_spec(format, explicit_spec, map); !s) return s.error();
  }
  return map;
}

std::size_t Recording::size() const {
  for (const auto& s : sensors) {
    if (s) return static_cast<std::size_t>(s->cols());
  }
  return t_ns.size();
}

double Recording::time_s(std::size_t i) const {
  if (!t_ns.empty()) return static_cast<double>(t_ns[i] - t_ns.front()) * 1e-9;
  return rate_hz > 0 ? static_cast<double>(i) / rate_hz : static_cast<double>(i);
}

namespace {

// Nanoseconds in an int64 reach +-9.2e18; half that keeps every difference of two stamps
// in range too, and still holds a ROS epoch stamp (1.7e18 ns) exactly.
constexpr double kMaxTimeNs = 4.6e18;

// Fills the recording block by block, straight from the reader's buffers.
class RecordingBuilder {
 public:
  RecordingBuilder(Recording& rec, const ColumnMap& map, const std::vector<int>& columns, double to_ns)
      : rec_(rec), to_ns_(to_ns) {
    auto slot = [&](int column) {
      return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), column) - columns.begin());
    };
    if (map.time) time_slot_ = static_cast<int>(slot(*map.time));
    if (map.temperature) temperature_slot_ = static_cast<int>(slot(*map.temperature));
    for (Sensor s : kAllSensors) {
      if (!map[s]) continue;
      const auto& cols = *map[s];
      sensors_.push_back({s, {slot(cols[0]), slot(cols[1]), slot(cols[2])}});
      rec_.sensors[s] = Eigen::Matrix3Xd();
    }
  }

  // Room for `rows` rows, growing to `expected_rows` at once when that is more.
  void reserve(std::size_t rows, std::size_t expected_rows) {
    size_ = rows;
    if (rows <= capacity_) return;
    capacity_ = std::max({rows, expected_rows, 2 * capacity_});
    if (time_slot_ >= 0) rec_.t_ns.resize(capacity_);
    if (temperature_slot_ >= 0) rec_.temperature.resize(capacity_);
    for (const auto& entry : sensors_) {
      Eigen::Matrix3Xd& x = *rec_.sensors[entry.first];
      const auto old_cols = static_cast<std::size_t>(x.cols());
      x.conservativeResize(3, static_cast<Eigen::Index>(capacity_));
      detail::advise_huge_pages(x.data() + 3 * old_cols, 3 * (capacity_ - old_cols) * sizeof(double));
    }
  }

  // Rows [offset, offset + rows): safe on two threads for disjoint ranges.
  void store(const std::vector<BlockColumn>& block, std::size_t rows, std::size_t offset) {
    if (time_slot_ >= 0) {
      const BlockColumn& t = block[static_cast<std::size_t>(time_slot_)];
      for (std::size_t i = 0; i < rows; ++i) rec_.t_ns[offset + i] = std::llround(t[i] * to_ns_);
    }
    if (temperature_slot_ >= 0) {
      const BlockColumn& T = block[static_cast<std::size_t>(temperature_slot_)];
      std::copy(T.begin(), T.begin() + static_cast<std::ptrdiff_t>(rows),
                rec_.temperature.begin() + static_cast<std::ptrdiff_t>(offset));
    }
    for (const auto& [sensor, slots] : sensors_) {
      detail::interleave_xyz(block[slots[0]].data(), block[slots[1]].data(), block[slots[2]].data(), rows,
                             rec_.sensors[sensor]->data() + 3 * offset);
    }
  }

  void finish() {
    if (time_slot_ >= 0) rec_.t_ns.resize(size_);
    if (temperature_slot_ >= 0) rec_.temperature.resize(size_);
    for (const auto& entry : sensors_) {
      rec_.sensors[entry.first]->conservativeResize(3, static_cast<Eigen::Index>(size_));
    }
  }

  Recording& rec_;
  double to_ns_;
  int time_slot_ = -1;
  int temperature_slot_ = -1;
  std::vector<std::pair<Sensor, std::array<std::size_t, 3>>> sensors_;
  std::size_t size_ = 0;
  std::size_t capacity_ = 0;
};

Status finish_timing(Recording& rec, const LoadOptions& options) {
  if (rec.t_ns.empty()) {
    rec.rate_hz = options.rate_hz;
    return Ok{};
  }
  if (rec.t_ns.size() < 2) return Ok{};
  MedianStep steps;
  for (std::int64_t t : rec.t_ns) steps.add(t);
  auto rate = rate_from_steps(steps, rec.path);
  if (!rate) return rate.error();
  rec.rate_hz = *rate;
  return Ok{};
}

}  // namespace

Error missing_columns(const TextFormat& format, Sensor sensor) {
  const char p = column_prefix(sensor);
  return (Message{} << fmt::format("{}: found no {} columns, expected {p}x,{p}y,{p}z (or acc_x/gyro_x/mag_x style "
                                   "names); the file's columns are: {cols}; name them with ",
                                   format.path, to_string(sensor), fmt::arg("p", p),
                                   fmt::arg("cols", fmt::join(format.names, ", ")))
                    << mention("LoadOptions::columns", fmt::format("{p}x=N,{p}y=N,{p}z=N", fmt::arg("p", p))))
      .error(ErrorCode::bad_input);
}

Error no_sample_rate(const std::string& path, std::string_view why) {
  return (Message{} << path << ": no time column and no sample rate" << why << ": give "
                    << ask_for("LoadOptions::rate_hz", "HZ"))
      .error(ErrorCode::bad_input);
}

Expected<double> rate_from_steps(MedianStep& steps, const std::string& path) {
  const std::int64_t median = steps.median();
  if (median <= 0) {
    return (Message{} << fmt::format("{}: the timestamps do not advance at ", path) << mention("LoadOptions::time_unit")
                      << fmt::format(" resolution (median step {} ns); check the time column and ", median)
                      << mention("LoadOptions::time_unit"))
        .error(ErrorCode::bad_input);
  }
  return 1e9 / static_cast<double>(median);
}

double nanoseconds_per(TimeUnit unit) {
  return unit == TimeUnit::s ? 1e9 : unit == TimeUnit::ms ? 1e6 : unit == TimeUnit::us ? 1e3 : 1.0;
}

double time_limit(TimeUnit unit) { return kMaxTimeNs / nanoseconds_per(unit); }

Status LoadOptions::validate() const {
  if (!(rate_hz >= 0) || !std::isfinite(rate_hz)) {
    return Error{fmt::format("rate {} Hz: expected a rate > 0 (0: from the time column)", rate_hz)};
  }
  if (threads < 0) return Error{fmt::format("{} threads: expected >= 0 (0: as the file's size suits)", threads)};
  if (instance < -1) return Error{fmt::format("instance {}: expected >= 0 (-1: the only one)", instance)};
  return Ok{};
}

Expected<Recording> load_recording(const std::string& path, const LoadOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  if (is_log(path)) {
    auto rec = load_log(path, options);
    if (rec && options.on_rows) options.on_rows(*rec, 0, rec->size());
    return rec;
  }
  auto format = inspect_text(path, options.skip_lines);
  if (!format) return format.error();
  auto map = resolve_columns(*format, options.columns, options.primary);
  if (!map) return map.error();
  for (Sensor s : options.required) {
    if (!(*map)[s]) {
      return missing_columns(*format, s);
    }
  }
  if (options.only_required) {
    for (Sensor s : kAllSensors) {
      if (std::find(options.required.begin(), options.required.end(), s) == options.required.end()) (*map)[s].reset();
    }
  }
  if (!options.read_time) map->time.reset();
  if (!options.read_temperature) map->temperature.reset();
  ReadOptions read;
  read.threads = options.threads;
  read.progress = options.progress;
  if (map->time) {
    read.columns.push_back(*map->time);
    read.increasing_column = *map->time;
  }
  for (Sensor s : kAllSensors) {
    if (!(*map)[s]) continue;
    for (int c : *(*map)[s]) {
      if (std::find(read.columns.begin(), read.columns.end(), c) == read.columns.end()) read.columns.push_back(c);
    }
  }
  if (map->temperature &&
      std::find(read.columns.begin(), read.columns.end(), *map->temperature) == read.columns.end()) {
    read.columns.push_back(*map->temperature);
  }
  Recording rec;
  rec.path = path;
  const double to_ns = nanoseconds_per(options.time_unit);
  if (map->time) read.increasing_limit = time_limit(options.time_unit);
  RecordingBuilder builder(rec, *map, read.columns, to_ns);
  read.sink.reserve = [&](std::size_t rows, std::size_t expected) { builder.reserve(rows, expected); };
  read.sink.store = [&](const std::vector<BlockColumn>& block, std::size_t rows, std::size_t offset) {
    builder.store(block, rows, offset);
    if (options.on_rows) options.on_rows(rec, offset, rows);
  };
  auto table = read_text_table(*format, read);
  if (!table) return table.error();
  builder.finish();
  if (auto s = finish_timing(rec, options); !s) return s.error();
  return rec;
}

}  // namespace triax::io
