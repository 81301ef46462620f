#include "triax/io/dataflash.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <optional>

#include "byte_source.hpp"
#include "log_parse.hpp"
#include "stream_collector.hpp"

namespace triax::io {
namespace {

using detail::ByteSource;
using detail::little;
using detail::StreamCollector;

constexpr std::uint8_t kHead1 = 0xA3, kHead2 = 0x95, kFmtId = 128;
constexpr std::size_t kFmtLength = 89;

// A column of a message: its format character and place (from the 3-byte header on).
struct Column {
  std::string name;
  char type = 0;
  std::size_t offset = 0;
};

struct Format {
  std::string name;
  std::size_t length = 0;  // with the header
  std::vector<Column> columns;
  enum class Role { other, parameter, text } role = Role::other;
  const Column* find(const std::string& column) const {
    for (const Column& c : columns) {
      if (c.name == column) return &c;
    }
    return nullptr;
  }
};

std::size_t type_size(char t) {
  switch (t) {
    case 'b':
    case 'B':
    case 'M':
      return 1;
    case 'h':
    case 'H':
    case 'c':
    case 'C':
    case 'g':
      return 2;
    case 'i':
    case 'I':
    case 'f':
    case 'e':
    case 'E':
    case 'L':
    case 'n':
      return 4;
    case 'q':
    case 'Q':
    case 'd':
      return 8;
    case 'N':
      return 16;
    case 'Z':
    case 'a':
      return 64;
    default:
      return 0;
  }
}

float half_to_float(std::uint16_t h) {
  const int exponent = (h >> 10) & 0x1F, mantissa = h & 0x3FF;
  const float sign = (h & 0x8000) ? -1.0f : 1.0f;
  if (exponent == 0) return sign * std::ldexp(static_cast<float>(mantissa), -24);
  if (exponent == 31) return mantissa ? std::nanf("") : sign * INFINITY;
  return sign * std::ldexp(static_cast<float>(mantissa + 1024), exponent - 25);
}

// A number column's value, with the scaling its format character carries (c, C, e, E: 0.01;
// L: 1e-7), applied once.
std::optional<double> number(const std::uint8_t* message, const Column& c) {
  const std::uint8_t* p = message + 3 + c.offset;
  switch (c.type) {
    case 'b':
      return little<std::int8_t>(p);
    case 'B':
    case 'M':
      return little<std::uint8_t>(p);
    case 'h':
      return little<std::int16_t>(p);
    case 'H':
      return little<std::uint16_t>(p);
    case 'i':
      return little<std::int32_t>(p);
    case 'I':
      return little<std::uint32_t>(p);
    case 'q':
      return static_cast<double>(little<std::int64_t>(p));
    case 'Q':
      return static_cast<double>(little<std::uint64_t>(p));
    case 'f':
      return little<float>(p);
    case 'd':
      return little<double>(p);
    case 'g':
      return half_to_float(little<std::uint16_t>(p));
    case 'c':
      return little<std::int16_t>(p) * 0.01;
    case 'C':
      return little<std::uint16_t>(p) * 0.01;
    case 'e':
      return little<std::int32_t>(p) * 0.01;
    case 'E':
      return little<std::uint32_t>(p) * 0.01;
    case 'L':
      return little<std::int32_t>(p) * 1e-7;
    default:
      return std::nullopt;
  }
}

std::string text(const std::uint8_t* message, const Column& c) {
  const char* p = reinterpret_cast<const char*>(message + 3 + c.offset);
  const std::size_t size = type_size(c.type);
  return {p, static_cast<std::size_t>(std::find(p, p + size, '\0') - p)};
}

// The IMU and compass messages, by name: which columns hold what.
struct Kind {
  std::vector<Sensor> sensors;
  PerSensor<std::array<const Column*, 3>> value;  // x y z
  const Column* time = nullptr;                   // SampleUS, else TimeUS (µs), else TimeMS (ms)
  double time_to_ns = 1000.0;
  const Column* instance = nullptr;
  const Column* temperature = nullptr;
  bool compass = false;                  // MAG: the logged field is calibrated, undone with the parameters
  std::array<const Column*, 3> motor{};  // MAG's motor offsets
  std::array<const Column*, 3> logged_offsets{};
  int fixed_instance = 0;  // IMU2 -> 1
  std::string topic;       // IMU, ACC, GYR, MAG
};

std::optional<Kind> kind_of(const Format& f) {
  Kind k;
  std::string base = f.name;
  if (base.size() == 4 && (base[3] == '2' || base[3] == '3') && base.rfind("IMU", 0) == 0) {
    k.fixed_instance = base[3] - '1';
    base = "IMU";
  } else if (base.size() == 4 && (base[3] == '2' || base[3] == '3') && base.rfind("MAG", 0) == 0) {
    k.fixed_instance = base[3] - '1';
    base = "MAG";
  }
  const auto triple = [&](Sensor s, const char* prefix) {
    const std::string p(prefix);
    const Column* x = f.find(p + "X");
    const Column* y = f.find(p + "Y");
    const Column* z = f.find(p + "Z");
    if (!x || !y || !z) return false;
    k.value[s] = {x, y, z};
    k.sensors.push_back(s);
    return true;
  };
  if (base == "IMU") {
    if (!triple(Sensor::accelerometer, "Acc") || !triple(Sensor::gyroscope, "Gyr")) return std::nullopt;
    k.temperature = f.find("T");
  } else if (base == "ACC") {
    if (!triple(Sensor::accelerometer, "Acc")) return std::nullopt;
  } else if (base == "GYR") {
    if (!triple(Sensor::gyroscope, "Gyr")) return std::nullopt;
  } else if (base == "MAG") {
    if (!triple(Sensor::magnetometer, "Mag")) return std::nullopt;
    k.compass = true;
    k.motor = {f.find("MOX"), f.find("MOY"), f.find("MOZ")};
    if (!k.motor[0]) k.motor = {f.find("MOfsX"), f.find("MOfsY"), f.find("MOfsZ")};
    k.logged_offsets = {f.find("OfsX"), f.find("OfsY"), f.find("OfsZ")};
  } else {
    return std::nullopt;
  }
  k.topic = base;
  k.time = f.find("SampleUS");
  if (!k.time) k.time = f.find("TimeUS");
  if (!k.time) {
    k.time = f.find("TimeMS");
    k.time_to_ns = 1e6;
  }
  if (!k.time) return std::nullopt;
  k.instance = f.find("I");
  return k;
}

// A field that numbers something (an instance, a batch) as an int; none where it holds no
// whole number in 0..most (a damaged or hostile message: a cast of 2e18 or NaN to int is
// undefined).
std::optional<int> whole_number(std::optional<double> v, int most) {
  if (!v || !(*v >= 0 && *v <= most) || *v != std::floor(*v)) return std::nullopt;
  return static_cast<int>(*v);
}

class Parser {
 public:
  Parser(std::string path, ByteSource source) : path_(std::move(path)), src_(std::move(source)) {}
  Status run(const ProgressCallback& progress);

  LogContents contents;
  const LogStream* wanted = nullptr;
  LogSink sink;

 private:
  void define(const std::uint8_t* m);
  void handle(const Format& f, const std::uint8_t* m);
  void sample(const Format& f, const Kind& k, const std::uint8_t* m);
  double parameter(const std::string& name, double fallback) const;
  Eigen::Vector3d raw_field(const Kind& k, int instance, const std::uint8_t* m, const Eigen::Vector3d& field);
  // A compass's correction as the parameters stand (cached until a COMPASS_* parameter changes).
  struct Correction {
    bool known = false;  // the offsets are in the parameters
    Eigen::Vector3d offsets = Eigen::Vector3d::Zero();
    Eigen::Matrix3d inverse = Eigen::Matrix3d::Identity();  // (s M)^-1
    bool invertible = true;
  };
  const Correction& correction(int instance);
  std::map<int, Correction> corrections_;
  bool resync(std::uint64_t from);

  std::string path_;
  ByteSource src_;
  std::map<std::uint8_t, Format> formats_;
  std::array<bool, 256> defined_{};  // formats_ holds the type
  std::map<std::uint8_t, std::optional<Kind>> kinds_;
  std::map<std::string, std::size_t> parameters_;  // index in contents.parameters
  std::map<std::pair<std::string, int>, StreamCollector> streams_;
  std::map<std::string, std::size_t> bad_instances_;  // messages skipped, by topic
  bool compass_without_parameters_ = false;
  // The batch sampler: ISBH announces a batch (sensor, instance, multiplier, first sample's
  // time, rate), its ISBD packets carry 32 samples a packet.
  struct Batch {
    bool gyroscope = false;
    int instance = 0;
    double multiplier = 0, rate_hz = 0;
    double first_us = 0;
  };
  void batch_header(const Format& f, const std::uint8_t* m);
  void batch_data(const Format& f, const std::uint8_t* m);
  StreamCollector& collector(const std::string& topic, int instance, const std::vector<Sensor>& sensors,
                             bool temperature, const std::string& note,
                             const PerSensor<std::string>& units = {"m/s^2", "rad/s", "mGauss"});
  std::map<int, Batch> batches_;  // by ISBH.N
  // FMTU/UNIT/MULT: each format's columns' unit and multiplier ids, and what the ids mean.
  void units_message(const Format& f, const std::uint8_t* m);
  PerSensor<std::string> stream_units(std::uint8_t type, const Format& f, const Kind& k) const;
  std::map<std::uint8_t, std::pair<std::string, std::string>> column_units_;  // by format type
  std::map<char, std::string> unit_labels_;
  std::map<char, double> multipliers_;
};

bool Parser::resync(std::uint64_t from) {
  src_.seek(from);
  while (src_.skip_to(kHead1)) {
    auto head = src_.peek(3);
    if (!head) return false;
    const std::uint8_t* h = head->data();
    if (h[1] == kHead2 && (h[2] == kFmtId || defined_[h[2]])) return true;
    src_.take(1);
  }
  return false;
}

Status Parser::run(const ProgressCallback& progress) {
  contents.path = path_;
  contents.format = "ArduPilot DataFlash";
  std::uint64_t last_progress = 0;
  while (!src_.at_end()) {
    const std::uint64_t at = src_.offset();
    auto head = src_.peek(3);
    if (!head) {
      contents.warnings.push_back(
          fmt::format("{}:{}: the log ends within a message header ({} bytes left): read up "
                      "to there",
                      path_, at, src_.size() - at));
      break;
    }
    const std::uint8_t* h = head->data();
    const bool known = h[0] == kHead1 && h[1] == kHead2 && (h[2] == kFmtId || defined_[h[2]]);
    if (!known) {
      const bool found = resync(at + 1);
      contents.warnings.push_back(
          found ? fmt::format("{}:{}: found bytes {:02x} {:02x} {:02x}, expected a message header (A3 95 and a defined "
                              "type): skipped {} damaged bytes",
                              path_, at, h[0], h[1], h[2], src_.offset() - at)
                : fmt::format("{}:{}: found bytes {:02x} {:02x} {:02x}, expected a message header (A3 95 and a defined "
                              "type), and none after it: read up to there",
                              path_, at, h[0], h[1], h[2]));
      if (!found) break;
      continue;
    }
    const std::size_t length = h[2] == kFmtId ? kFmtLength : formats_[h[2]].length;
    auto message = src_.take(length);
    if (!message) {
      contents.warnings.push_back(
          fmt::format("{}:{}: the log ends within a message of {} bytes ({} left): read up to "
                      "there",
                      path_, at, length, src_.size() - at));
      break;
    }
    if (h[2] == kFmtId) {
      define(message->data());
    } else {
      handle(formats_[message->data()[2]], message->data());
    }
    if (progress && src_.offset() - last_progress > (std::uint64_t{1} << 22)) {
      last_progress = src_.offset();
      progress(src_.offset(), src_.size());
    }
  }
  for (auto& [key, c] : streams_) {
    c.finish(sink);
    contents.streams.push_back(c.stream());
  }
  std::sort(contents.streams.begin(), contents.streams.end(),
            [](const LogStream& a, const LogStream& b) { return a.name < b.name; });
  for (const auto& [topic, count] : bad_instances_) {
    contents.warnings.push_back(
        fmt::format("{}: {} {} message{} skipped: {} instance (I) is not a whole number 0-255, as ArduPilot logs it",
                    path_, count, topic, count == 1 ? "" : "s", count == 1 ? "its" : "their"));
  }
  if (compass_without_parameters_) {
    contents.warnings.push_back(
        fmt::format("{}: MAG logged before the log's COMPASS_* parameters: its calibration was undone with the "
                    "offsets MAG logs (whole milligauss) and no soft-iron matrix",
                    path_));
  }
  if (progress) progress(src_.size(), src_.size());
  return Ok{};
}

void Parser::define(const std::uint8_t* m) {
  Format f;
  const std::uint8_t type = m[3];
  f.length = m[4];
  const auto field = [&](std::size_t offset, std::size_t size) {
    const char* p = reinterpret_cast<const char*>(m + offset);
    return std::string(p, static_cast<std::size_t>(std::find(p, p + size, '\0') - p));
  };
  f.name = field(5, 4);
  const std::string types = field(9, 16), names = field(25, 64);
  std::size_t offset = 0, pos = 0;
  for (char t : types) {
    std::size_t comma = names.find(',', pos);
    if (comma == std::string::npos) comma = names.size();
    Column c;
    c.name = names.substr(std::min(pos, names.size()), comma - std::min(pos, names.size()));
    pos = comma + 1;
    c.type = t;
    c.offset = offset;
    const std::size_t size = type_size(t);
    offset += size;
    f.columns.push_back(std::move(c));
    if (size == 0) break;
  }
  // Never a redefinition of FMT itself; a format character triax does not know, or columns
  // that do not fit the length, leave the message to be skipped by its length.
  if (type == kFmtId || f.length < 3) return;
  if (offset + 3 > f.length || (!f.columns.empty() && type_size(f.columns.back().type) == 0)) f.columns.clear();
  f.role = f.name == "PARM" ? Format::Role::parameter : f.name == "MSG" ? Format::Role::text : Format::Role::other;
  formats_[type] = f;
  defined_[type] = true;
  kinds_[type] = kind_of(formats_[type]);
}

double Parser::parameter(const std::string& name, double fallback) const {
  auto it = parameters_.find(name);
  return it == parameters_.end() ? fallback : contents.parameters[it->second].value;
}

void Parser::handle(const Format& f, const std::uint8_t* m) {
  if (f.role == Format::Role::parameter) {
    const Column* name = f.find("Name");
    const Column* value = f.find("Value");
    if (!name || !value) return;
    const std::string key = text(m, *name);
    const auto v = number(m, *value);
    if (key.empty() || !v) return;
    if (key.rfind("COMPASS_", 0) == 0) corrections_.clear();
    auto [it, inserted] = parameters_.try_emplace(key, contents.parameters.size());
    if (inserted) {
      contents.parameters.push_back({key, *v});
    } else {
      contents.parameters[it->second].value = *v;
    }
    return;
  }
  if (f.role == Format::Role::text) {
    if (const Column* c = f.find("Message"); c && contents.description.size() < 8) {
      const std::string line = text(m, *c);
      if (line.rfind("Ardu", 0) == 0 || line.rfind("ChibiOS", 0) == 0 || line.find("Pixhawk") != std::string::npos ||
          line.rfind("Rover", 0) == 0 || line.rfind("Blimp", 0) == 0 || line.rfind("AntennaTracker", 0) == 0) {
        contents.description.push_back(line);
      }
    }
    return;
  }
  if (f.name == "FMTU" || f.name == "UNIT" || f.name == "MULT") return units_message(f, m);
  if (f.name == "ISBH") return batch_header(f, m);
  if (f.name == "ISBD") return batch_data(f, m);
  auto kind = kinds_.find(m[2]);
  if (kind == kinds_.end() || !kind->second) return;
  sample(f, *kind->second, m);
}

// libraries/AP_Logger/LogStructure.h: FMTU gives, per format, a unit id and a multiplier id
// per column (UnitIds, MultIds); UNIT and MULT say what the ids are ("m/s/s", 1e-3). The
// multipliers describe the scaling the format characters already apply (c, C, e, E) or the
// one the value is in (MAG's int16 milligauss: Gauss x 1e-3): they name the unit, and are
// never applied a second time.
void Parser::units_message(const Format& f, const std::uint8_t* m) {
  if (f.name == "FMTU") {
    const Column *type = f.find("FmtType"), *units = f.find("UnitIds"), *mults = f.find("MultIds");
    if (type && units && mults) {
      column_units_[static_cast<std::uint8_t>(number(m, *type).value_or(0))] = {text(m, *units), text(m, *mults)};
    }
  } else if (f.name == "UNIT") {
    const Column *id = f.find("Id"), *label = f.find("Label");
    if (id && label) unit_labels_[static_cast<char>(number(m, *id).value_or(0))] = text(m, *label);
  } else {
    const Column *id = f.find("Id"), *mult = f.find("Mult");
    if (id && mult) multipliers_[static_cast<char>(number(m, *id).value_or(0))] = number(m, *mult).value_or(0);
  }
}

PerSensor<std::string> Parser::stream_units(std::uint8_t type, const Format& f, const Kind& k) const {
  PerSensor<std::string> units{"m/s^2", "rad/s", "mGauss"};
  auto ids = column_units_.find(type);
  if (ids == column_units_.end()) return units;  // an older log: the units ArduPilot has always used
  for (Sensor s : k.sensors) {
    const Column* column = k.value[s][0];
    const auto index = static_cast<std::size_t>(column - f.columns.data());
    if (index >= ids->second.first.size() || index >= ids->second.second.size()) continue;
    auto label = unit_labels_.find(ids->second.first[index]);
    auto mult = multipliers_.find(ids->second.second[index]);
    if (label == unit_labels_.end()) continue;
    std::string name = label->second == "m/s/s" ? "m/s^2" : label->second == "Gauss" ? "gauss" : label->second;
    // The format character's own scaling is the multiplier's: only MAG's int16 milligauss is left.
    const bool scaled_by_type = std::string("cCeEL").find(column->type) != std::string::npos;
    if (mult != multipliers_.end() && !scaled_by_type && mult->second != 1 && mult->second != 0) {
      if (std::abs(mult->second - 1e-3) < 1e-12) {
        name = name == "gauss" ? "mGauss" : "m" + name;
      } else {
        name = fmt::format("{} x {}", name, mult->second);
      }
    }
    units[s] = name;
  }
  return units;
}

// AP_InertialSensor::BatchSampler (libraries/AP_InertialSensor/LogStructure.h: ISBH type 0
// accelerometer, 1 gyroscope; ISBD x, y, z as int16[32], the value raw / mul). Its samples are
// taken after the backend's _rotate_and_correct_*: calibrated, unfiltered, at the sensor's rate.
void Parser::batch_header(const Format& f, const std::uint8_t* m) {
  const Column *n = f.find("N"), *type = f.find("type"), *instance = f.find("instance"), *mul = f.find("mul"),
               *first = f.find("SampleUS"), *rate = f.find("smp_rate");
  if (!n || !type || !mul || !first || !rate) return;
  Batch b;
  b.gyroscope = number(m, *type).value_or(-1) == 1;
  const bool accelerometer = number(m, *type).value_or(-1) == 0;
  const auto batch_instance = instance ? whole_number(number(m, *instance), 255) : std::optional<int>(0);
  const auto number_of_batch = whole_number(number(m, *n), 65535);  // ISBH.N is a uint16
  if (!batch_instance || !number_of_batch) return;                  // no batch to find its packets by
  b.instance = *batch_instance;
  b.multiplier = number(m, *mul).value_or(0);
  b.first_us = number(m, *first).value_or(-1);
  b.rate_hz = number(m, *rate).value_or(0);
  const int key = *number_of_batch;
  // A batch that cannot be timed or scaled is no batch: its packets are left.
  if ((!b.gyroscope && !accelerometer) || !(b.multiplier > 0) || !(b.rate_hz > 0) || !(b.first_us >= 0)) {
    batches_.erase(key);
    return;
  }
  batches_[key] = b;
}

void Parser::batch_data(const Format& f, const std::uint8_t* m) {
  const Column *n = f.find("N"), *seqno = f.find("seqno");
  const std::array<const Column*, 3> axes{f.find("x"), f.find("y"), f.find("z")};
  if (!n || !seqno || !axes[0] || !axes[1] || !axes[2]) return;
  for (const Column* a : axes) {
    if (a->type != 'a') return;
  }
  const auto number_of_batch = whole_number(number(m, *n), 65535);
  if (!number_of_batch) return;
  auto it = batches_.find(*number_of_batch);
  if (it == batches_.end()) return;
  const Batch& b = it->second;
  const Sensor sensor = b.gyroscope ? Sensor::gyroscope : Sensor::accelerometer;
  StreamCollector& c = collector(b.gyroscope ? "ISB_GYR" : "ISB_ACC", b.instance, {sensor}, false,
                                 "calibrated by ArduPilot before logging (INS offsets applied), unfiltered at the "
                                 "sensor's rate: the batch sampler (ISBH/ISBD)");
  if (wanted && !c.wanted()) return;
  const double first_sample = 32.0 * number(m, *seqno).value_or(0);
  PerSensor<Eigen::Vector3d> v;
  for (int k = 0; k < 32; ++k) {
    for (int a = 0; a < 3; ++a) {
      v[sensor][a] = little<std::int16_t>(m + 3 + axes[static_cast<std::size_t>(a)]->offset + 2 * k) / b.multiplier;
    }
    const double t_ns = b.first_us * 1e3 + (first_sample + k) * 1e9 / b.rate_hz;
    if (!(t_ns < 4.5e18)) {
      c.skip();
      continue;
    }
    c.add(static_cast<std::int64_t>(std::llround(t_ns)), v, std::nullopt, sink);
  }
}

StreamCollector& Parser::collector(const std::string& topic, int instance, const std::vector<Sensor>& sensors,
                                   bool temperature, const std::string& note, const PerSensor<std::string>& units) {
  auto key = std::make_pair(topic, instance);
  auto it = streams_.find(key);
  if (it == streams_.end()) {
    LogStream s;
    s.topic = topic;
    s.instance = instance;
    s.name = fmt::format("{}[{}]", topic, instance);
    s.sensors = sensors;
    s.units = units;
    s.temperature = temperature;
    s.note = note;
    const bool chosen = wanted && wanted->topic == s.topic && wanted->instance == s.instance;
    it = streams_.emplace(key, StreamCollector(std::move(s), chosen)).first;
  }
  return it->second;
}

// (s M)^-1 and OFS of a compass, as raw_field below uses them.
const Parser::Correction& Parser::correction(int instance) {
  auto it = corrections_.find(instance);
  if (it != corrections_.end()) return it->second;
  const std::string n = instance == 0 ? "" : std::to_string(instance + 1);
  const char* axes[3] = {"X", "Y", "Z"};
  Correction c;
  c.known = parameters_.count("COMPASS_OFS" + n + "_X") > 0;
  Eigen::Vector3d diagonal, off_diagonal;
  for (int a = 0; a < 3; ++a) {
    c.offsets[a] = parameter("COMPASS_OFS" + n + "_" + axes[a], 0.0);
    diagonal[a] = parameter("COMPASS_DIA" + n + "_" + axes[a], 0.0);
    off_diagonal[a] = parameter("COMPASS_ODI" + n + "_" + axes[a], 0.0);
  }
  if (diagonal.isZero()) diagonal.setOnes();
  Eigen::Matrix3d M;
  M << diagonal.x(), off_diagonal.x(), off_diagonal.y(), off_diagonal.x(), diagonal.y(), off_diagonal.z(),
      off_diagonal.y(), off_diagonal.z(), diagonal.z();
  double scale = parameter("COMPASS_SCALE" + n, 0.0);
  if (!(scale >= 1.0 / 1.5 && scale <= 1.5)) scale = 1.0;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(scale * M);
  c.invertible = lu.isInvertible();
  if (c.invertible) c.inverse = lu.inverse();
  return corrections_.emplace(instance, c).first->second;
}

// ArduPilot logs MAG as AP_Compass_Backend::correct_field leaves it, in milligauss:
//   field = M (s (raw + OFS)) + motor,  M = [[DIA_X ODI_X ODI_Y] [ODI_X DIA_Y ODI_Z] [ODI_Y ODI_Z DIA_Z]],
// s = COMPASS_SCALE where 1/1.5 <= s <= 1.5 (else 1), M the identity where DIA is zero. The raw
// (rotated) field is (s M)^-1 (field - motor) - OFS, with the parameters as they stand when
// the sample is logged; before any, with the offsets MAG logs.
Eigen::Vector3d Parser::raw_field(const Kind& k, int instance, const std::uint8_t* m, const Eigen::Vector3d& field) {
  Eigen::Vector3d motor = Eigen::Vector3d::Zero(), logged = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) {
    if (k.motor[a]) motor[a] = number(m, *k.motor[a]).value_or(0.0);
    if (k.logged_offsets[a]) logged[a] = number(m, *k.logged_offsets[a]).value_or(0.0);
  }
  const Correction& c = correction(instance);
  if (!c.invertible) return Eigen::Vector3d::Constant(std::nan(""));
  if (!c.known) compass_without_parameters_ = true;
  return c.inverse * (field - motor) - (c.known ? c.offsets : logged);
}

void Parser::sample(const Format& f, const Kind& k, const std::uint8_t* m) {
  int instance = k.fixed_instance;
  if (k.instance) {
    // ArduPilot's instances are uint8: anything else is a damaged message, counted and said.
    const auto i = whole_number(number(m, *k.instance), 255);
    if (!i) {
      ++bad_instances_[k.topic];
      return;
    }
    instance = *i;
  }
  const std::string note =
      k.compass ? "logged with ArduPilot's calibration applied (AP_Compass_Backend::correct_field); given back raw "
                  "(rotated to the body frame) with the log's COMPASS_* parameters"
      : k.topic == "IMU" ? "calibrated and filtered by ArduPilot before logging (INS_ACCOFFS/ACCSCAL/GYROFFS applied)"
                         : "the sensor's readings before ArduPilot's calibration (raw IMU logging)";
  StreamCollector& c =
      collector(k.topic, instance, k.sensors, k.temperature != nullptr, note, stream_units(m[2], f, k));
  if (wanted && !c.wanted()) return;
  const auto stamp = number(m, *k.time);
  if (!stamp || !(*stamp >= 0) || *stamp > 4.5e18 / k.time_to_ns) {
    c.skip();
    return;
  }
  PerSensor<Eigen::Vector3d> v;
  for (Sensor s : k.sensors) {
    for (int a = 0; a < 3; ++a) v[s][a] = number(m, *k.value[s][static_cast<std::size_t>(a)]).value_or(std::nan(""));
  }
  if (k.compass) v[Sensor::magnetometer] = raw_field(k, instance, m, v[Sensor::magnetometer]);
  std::optional<double> temperature;
  if (k.temperature) temperature = number(m, *k.temperature);
  c.add(static_cast<std::int64_t>(std::llround(*stamp * k.time_to_ns)), v, temperature, sink);
}

}  // namespace

bool is_dataflash(const std::string& path) {
  return detail::file_starts_with(path, std::array<std::uint8_t, 3>{kHead1, kHead2, kFmtId});
}

Expected<LogContents> inspect_dataflash(const std::string& path, const ProgressCallback& progress) {
  return detail::inspect_with<Parser>(path, progress);
}

Status read_dataflash(const std::string& path, const LogStream& stream, const LogSink& sink,
                      const ProgressCallback& progress) {
  return detail::read_with<Parser>(path, stream, sink, progress);
}

}  // namespace triax::io
