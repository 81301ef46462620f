#include "triax/io/ulog.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <optional>

#include "byte_source.hpp"
#include "log_parse.hpp"
#include "px4_calibration.hpp"
#include "stream_collector.hpp"

namespace triax::io {
namespace {

using detail::ByteSource;
using detail::little;

constexpr std::array<std::uint8_t, 7> kMagic{0x55, 0x4C, 0x6F, 0x67, 0x01, 0x12, 0x35};
constexpr std::array<std::uint8_t, 8> kSyncMagic{0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12};

// One field of a format message, its place in the payload resolved.
struct Field {
  std::string name;
  std::string type;  // a base type or another format's name
  std::size_t count = 1;
  std::size_t offset = 0;
  std::size_t element = 0;  // bytes of one element
};

struct Format {
  std::string name;
  std::vector<Field> fields;
  std::size_t size = 0;
  bool resolved = false;
};

std::size_t base_size(const std::string& type) {
  static const std::map<std::string, std::size_t> sizes{
      {"int8_t", 1},  {"uint8_t", 1},  {"int16_t", 2}, {"uint16_t", 2}, {"int32_t", 4}, {"uint32_t", 4},
      {"int64_t", 8}, {"uint64_t", 8}, {"float", 4},   {"double", 8},   {"bool", 1},    {"char", 1}};
  auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

// A number of any base type at `offset`; nothing where the payload is too short or the type
// is not a number.
std::optional<double> number_at(std::span<const std::uint8_t> payload, const Field& f, std::size_t index = 0) {
  const std::size_t at = f.offset + index * f.element;
  if (index >= f.count || at + f.element > payload.size()) return std::nullopt;
  const std::uint8_t* p = payload.data() + at;
  const std::string& t = f.type;
  if (t == "float") return little<float>(p);
  if (t == "double") return little<double>(p);
  if (t == "int8_t") return little<std::int8_t>(p);
  if (t == "uint8_t" || t == "bool") return little<std::uint8_t>(p);
  if (t == "int16_t") return little<std::int16_t>(p);
  if (t == "uint16_t") return little<std::uint16_t>(p);
  if (t == "int32_t") return little<std::int32_t>(p);
  if (t == "uint32_t") return little<std::uint32_t>(p);
  if (t == "int64_t") return static_cast<double>(little<std::int64_t>(p));
  if (t == "uint64_t") return static_cast<double>(little<std::uint64_t>(p));
  return std::nullopt;
}

std::optional<std::uint64_t> u64_at(std::span<const std::uint8_t> payload, const Field& f) {
  if (f.type != "uint64_t" || f.offset + 8 > payload.size()) return std::nullopt;
  return little<std::uint64_t>(payload.data() + f.offset);
}

// What a topic of interest holds, and where.
// Copies of the fields: a format defined again later must not change a subscription's.
struct Layout {
  std::vector<Sensor> sensors;
  PerSensor<std::array<Field, 3>> value;        // x y z
  PerSensor<std::array<std::size_t, 3>> index;  // element of an array field
  Field time;                                   // timestamp_sample, else timestamp
  std::optional<Field> temperature;
  std::optional<Field> device_id;
  PerSensor<std::string> units;
  std::string note;
  bool px4_mag = false;  // vehicle_magnetometer: PX4's correction undone with the parameters
};

const Field* field(const Format& f, const std::string& name) {
  for (const Field& x : f.fields) {
    if (x.name == name) return &x;
  }
  return nullptr;
}

// The IMU topics PX4 logs, by their fields (layouts change between versions, names do not).
std::optional<Field> copy_of(const Field* f) { return f ? std::optional<Field>(*f) : std::nullopt; }

std::optional<Layout> layout_of(const Format& f) {
  Layout l;
  const Field* time = field(f, "timestamp_sample");
  if (!time || time->type != "uint64_t") time = field(f, "timestamp");
  if (f.name == "sensor_combined") time = field(f, "timestamp");  // the gyroscope's stamp
  if (!time || time->type != "uint64_t") return std::nullopt;
  l.time = *time;
  const auto triple = [&](Sensor s, const char* x, const char* y, const char* z) {
    const Field* a = field(f, x);
    const Field* b = field(f, y);
    const Field* c = field(f, z);
    if (!a || !b || !c) return false;
    l.value[s] = {*a, *b, *c};
    l.sensors.push_back(s);
    return true;
  };
  const auto array3 = [&](Sensor s, const char* name) {
    const Field* a = field(f, name);
    if (!a || a->count != 3) return false;
    l.value[s] = {*a, *a, *a};
    l.index[s] = {0, 1, 2};
    l.sensors.push_back(s);
    return true;
  };
  const std::string calibrated =
      "calibrated by PX4 before logging (v1.11 on: CAL_ACC*/CAL_GYRO*/CAL_MAG* and the board rotation applied)";
  const std::string raw = "the driver's readings, before PX4 applies its calibration (CAL_*)";
  if (f.name == "sensor_combined") {
    // The gyroscope's stamp; the accelerometer's is within a sample of it.
    if (!array3(Sensor::accelerometer, "accelerometer_m_s2") || !array3(Sensor::gyroscope, "gyro_rad"))
      return std::nullopt;
    l.note = calibrated;
  } else if (f.name == "sensor_accel" || f.name == "sensor_gyro" || f.name == "sensor_mag") {
    const Sensor s = f.name == "sensor_accel"  ? Sensor::accelerometer
                     : f.name == "sensor_gyro" ? Sensor::gyroscope
                                               : Sensor::magnetometer;
    if (!triple(s, "x", "y", "z")) return std::nullopt;
    l.temperature = copy_of(field(f, "temperature"));
    l.device_id = copy_of(field(f, "device_id"));
    l.note = raw;
  } else if (f.name == "vehicle_magnetometer") {
    if (!array3(Sensor::magnetometer, "magnetometer_ga")) return std::nullopt;
    l.device_id = copy_of(field(f, "device_id"));
    l.note = calibrated;
    l.px4_mag = true;
  } else {
    return std::nullopt;
  }
  l.units = {"m/s^2", "rad/s", "gauss"};
  return l;
}

// One subscription (a topic's instance) being read.
struct Subscription {
  std::string topic;
  int instance = 0;
  std::optional<Layout> layout;
  std::optional<detail::StreamCollector> collector;  // for the topics of interest
  // vehicle_magnetometer: the correction to undo, found at the first sample (and again when a
  // CAL_MAG or SENS_BOARD parameter changes).
  bool correction_found = false;
  std::optional<detail::Px4MagCorrection> correction;
};

class Parser {
 public:
  Parser(std::string path, ByteSource source) : path_(std::move(path)), src_(std::move(source)) {}

  // Every message to the end (or to damage that cannot be read past).
  Status run(const ProgressCallback& progress);

  LogContents contents;
  const LogStream* wanted = nullptr;  // read one stream: its samples to `sink`
  LogSink sink;

 private:
  Status header();
  Status message(char type, std::span<const std::uint8_t> body, std::uint64_t at);
  void format(std::span<const std::uint8_t> body);
  void info(std::span<const std::uint8_t> body);
  void parameter(std::span<const std::uint8_t> body);
  std::optional<double> parameter_value(const std::string& name) const;
  void find_correction(Subscription& s);
  Status flags(std::span<const std::uint8_t> body, std::uint64_t at);
  void subscribe(std::span<const std::uint8_t> body);
  void data(std::span<const std::uint8_t> body);
  bool resolve(Format& f, int depth);
  bool resync(std::uint64_t from);
  void finish();

  std::string path_;
  ByteSource src_;
  std::map<std::string, Format> formats_;
  std::map<std::string, std::size_t> parameter_index_;  // in contents.parameters
  std::map<std::uint16_t, std::shared_ptr<Subscription>> by_id_;
  std::vector<std::shared_ptr<Subscription>> subscriptions_;
  std::vector<std::uint64_t> appended_;  // offsets where appended data starts
  int release_ = 0;                      // 100 major + minor, from ver_sw_release (0: not known)
  std::size_t dropouts_ = 0;
  std::uint64_t dropout_ms_ = 0;
};

Status Parser::header() {
  auto h = src_.take(16);
  if (!h || !std::equal(kMagic.begin(), kMagic.end(), h->begin())) {
    return Error{fmt::format("{}: not a ULog file (expected the magic 'ULog' 01 12 35 in its first 16 bytes)", path_)};
  }
  contents.format = fmt::format("ULog v{}", (*h)[7]);
  return Ok{};
}

Status Parser::run(const ProgressCallback& progress) {
  contents.path = path_;
  if (auto s = header(); !s) return s;
  std::uint64_t last_progress = 0;
  while (!src_.at_end()) {
    const std::uint64_t at = src_.offset();
    if (!appended_.empty() && at >= appended_.front()) appended_.erase(appended_.begin());
    auto head = src_.take(3);
    if (!head) {
      contents.warnings.push_back(
          fmt::format("{}:{}: the log ends within a message header ({} bytes left): read up "
                      "to there",
                      path_, at, src_.size() - at));
      break;
    }
    const std::uint16_t size = little<std::uint16_t>(head->data());
    const char type = static_cast<char>((*head)[2]);
    // Data appended after a crash starts at its offset; what runs into it is cut short.
    if (!appended_.empty() && at + 3 + size > appended_.front()) {
      src_.seek(appended_.front());
      continue;
    }
    if (std::string_view("BFIMPQARDLCSO").find(type) == std::string_view::npos) {
      const std::uint64_t from = at;
      if (!resync(at + 1)) {
        contents.warnings.push_back(
            fmt::format("{}:{}: found a message of type 0x{:02x}, expected one of BFIMPQARDLCSO; no sync marker "
                        "after it: read up to there",
                        path_, from, static_cast<unsigned>(static_cast<std::uint8_t>(type))));
        break;
      }
      contents.warnings.push_back(
          fmt::format("{}:{}: found a message of type 0x{:02x}, expected one of BFIMPQARDLCSO: skipped {} damaged "
                      "bytes to the next sync marker",
                      path_, from, static_cast<unsigned>(static_cast<std::uint8_t>(type)), src_.offset() - from));
      continue;
    }
    auto body = src_.take(size);
    if (!body) {
      contents.warnings.push_back(
          fmt::format("{}:{}: the log ends within a message of {} bytes ({} left): read up to there", path_, at,
                      size + 3, src_.size() - at));
      break;
    }
    if (auto s = message(type, *body, at); !s) return s;
    if (progress && src_.offset() - last_progress > (std::uint64_t{1} << 22)) {
      last_progress = src_.offset();
      progress(src_.offset(), src_.size());
    }
  }
  finish();
  if (progress) progress(src_.size(), src_.size());
  return Ok{};
}

bool Parser::resync(std::uint64_t from) {
  src_.seek(from);
  while (src_.skip_to(kSyncMagic[0])) {
    auto window = src_.peek(kSyncMagic.size());
    if (!window) return false;
    if (std::equal(kSyncMagic.begin(), kSyncMagic.end(), window->begin())) {
      // The marker is the body of an S message that starts 3 bytes before it.
      src_.take(kSyncMagic.size());
      return true;
    }
    src_.take(1);
  }
  return false;
}

Status Parser::message(char type, std::span<const std::uint8_t> body, std::uint64_t at) {
  switch (type) {
    case 'B':
      return flags(body, at);
    case 'F':
      format(body);
      break;
    case 'I':
      info(body);
      break;
    case 'P':
      parameter(body);
      break;
    case 'A':
      subscribe(body);
      break;
    case 'R':
      if (body.size() >= 2) by_id_.erase(little<std::uint16_t>(body.data()));
      break;
    case 'D':
      data(body);
      break;
    case 'O':
      if (body.size() >= 2) {
        ++dropouts_;
        dropout_ms_ += little<std::uint16_t>(body.data());
      }
      break;
    default:  // M, Q, L, C, S: nothing triax needs
      break;
  }
  return Ok{};
}

Status Parser::flags(std::span<const std::uint8_t> body, std::uint64_t at) {
  if (body.size() < 40) return Ok{};
  const std::uint8_t* incompat = body.data() + 8;
  for (int i = 0; i < 8; ++i) {
    const std::uint8_t known = i == 0 ? 0x01 : 0x00;  // bit 0: data appended
    if (incompat[i] & ~known) {
      return Error{fmt::format("{}:{}: incompatible flag bits 0x{:02x} in byte {}: a ULog triax cannot read", path_, at,
                               incompat[i], i)};
    }
  }
  if (incompat[0] & 0x01) {
    for (int i = 0; i < 3; ++i) {
      const auto offset = little<std::uint64_t>(body.data() + 16 + 8 * i);
      if (offset > 0 && offset < src_.size()) appended_.push_back(offset);
    }
    std::sort(appended_.begin(), appended_.end());
  }
  return Ok{};
}

void Parser::format(std::span<const std::uint8_t> body) {
  const std::string text(body.begin(), body.end());
  const auto colon = text.find(':');
  if (colon == std::string::npos) return;
  Format f;
  f.name = text.substr(0, colon);
  std::size_t pos = colon + 1;
  while (pos < text.size()) {
    std::size_t end = text.find(';', pos);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(pos, end - pos);
    pos = end + 1;
    const auto space = item.find(' ');
    if (space == std::string::npos) continue;
    Field x;
    x.type = item.substr(0, space);
    x.name = item.substr(space + 1);
    if (const auto bracket = x.type.find('['); bracket != std::string::npos) {
      x.count = 0;
      for (std::size_t i = bracket + 1; i < x.type.size() && std::isdigit(static_cast<unsigned char>(x.type[i])); ++i)
        x.count = std::min<std::size_t>(x.count * 10 + static_cast<std::size_t>(x.type[i] - '0'), 65535);
      x.type = x.type.substr(0, bracket);
    }
    f.fields.push_back(std::move(x));
  }
  formats_[f.name] = std::move(f);
}

// Offsets and sizes, nested formats included (a depth cap stops a format that contains itself).
bool Parser::resolve(Format& f, int depth) {
  if (f.resolved) return true;
  if (depth > 16) return false;
  std::size_t offset = 0;
  for (Field& x : f.fields) {
    std::size_t element = base_size(x.type);
    if (element == 0) {
      auto nested = formats_.find(x.type);
      if (nested == formats_.end() || !resolve(nested->second, depth + 1)) return false;
      element = nested->second.size;
    }
    x.offset = offset;
    x.element = element;
    offset += element * x.count;
    if (offset > 65535) return false;  // no payload is larger
  }
  f.size = offset;
  f.resolved = true;
  return true;
}

void Parser::info(std::span<const std::uint8_t> body) {
  if (body.empty() || 1u + body[0] > body.size()) return;
  const std::string key(body.begin() + 1, body.begin() + 1 + body[0]);
  const std::string value(body.begin() + 1 + body[0], body.end());
  for (const char* name : {"ver_hw", "sys_name", "sys_mcu", "ver_sw_branch", "sys_os_name"}) {
    if (key.size() > std::strlen(name) && key.compare(key.size() - std::strlen(name), std::string::npos, name) == 0 &&
        key.rfind("char[", 0) == 0) {
      contents.description.push_back(fmt::format("{}: {}", name, value));
    }
  }
  if (key == "uint32_t ver_sw_release" && value.size() == 4) {
    const auto v = little<std::uint32_t>(reinterpret_cast<const std::uint8_t*>(value.data()));
    contents.description.push_back(
        fmt::format("ver_sw_release: v{}.{}.{}", v >> 24, (v >> 16) & 0xFF, (v >> 8) & 0xFF));
    release_ = static_cast<int>((v >> 24) * 100 + ((v >> 16) & 0xFF));
  }
}

void Parser::parameter(std::span<const std::uint8_t> body) {
  if (body.empty() || 1u + body[0] > body.size()) return;
  const std::string key(body.begin() + 1, body.begin() + 1 + body[0]);
  const auto value = body.subspan(1u + body[0]);
  const auto space = key.find(' ');
  if (space == std::string::npos || value.size() < 4) return;
  const std::string type = key.substr(0, space), name = key.substr(space + 1);
  double v = 0;
  if (type == "float") {
    v = little<float>(value.data());
  } else if (type == "int32_t") {
    v = little<std::int32_t>(value.data());
  } else {
    return;
  }
  auto [it, inserted] = parameter_index_.try_emplace(name, contents.parameters.size());
  if (inserted) {
    contents.parameters.push_back({name, v});
  } else {
    contents.parameters[it->second].value = v;
  }
  if (name.rfind("CAL_MAG", 0) == 0 || name.rfind("SENS_BOARD", 0) == 0) {
    for (auto& sub : subscriptions_) sub->correction_found = false;
  }
}

std::optional<double> Parser::parameter_value(const std::string& name) const {
  auto it = parameter_index_.find(name);
  if (it == parameter_index_.end()) return std::nullopt;
  return contents.parameters[it->second].value;
}

// vehicle_magnetometer given back raw: the correction PX4 applied, undone with the parameters as
// they stand; where it cannot be, the stream stays calibrated and its note says why.
void Parser::find_correction(Subscription& s) {
  s.correction_found = true;
  std::string why;
  const auto before = s.correction.has_value();
  if (release_ >= 112) {
    s.correction = detail::px4_mag_correction([this](const std::string& n) { return parameter_value(n); },
                                              s.collector->stream().device_id, &why);
  } else {
    // Before v1.12 the magnetometer drivers applied CAL_MAG* (sensor_mag equals
    // vehicle_magnetometer in the v1.11 sample log): what the reading was before is not known
    // to have been this formula, so nothing is undone.
    s.correction.reset();
    why = release_ == 0 ? "the log does not say its PX4 version" : "PX4 before v1.12";
  }
  LogStream& st = s.collector->stream();
  if (s.correction) {
    if (!st.device_id) st.device_id = s.correction->device_id;  // v1.11: the CAL_MAG_PRIME device
    st.note = fmt::format(
        "logged calibrated by PX4; given back raw with the log's CAL_MAG{}_* and its rotation (the in-flight bias "
        "estimate PX4 v1.12 on subtracts is not a parameter, and not undone)",
        s.correction->slot);
  } else if (before) {
    contents.warnings.push_back(fmt::format(
        "{}: {}: PX4's correction can no longer be undone ({}): its later samples left out", path_, st.name, why));
  } else {
    st.note = fmt::format("{} (not undone: {})", s.layout->note, why);
  }
}

void Parser::subscribe(std::span<const std::uint8_t> body) {
  if (body.size() < 4) return;
  auto s = std::make_shared<Subscription>();
  s->instance = body[0];
  const auto id = little<std::uint16_t>(body.data() + 1);
  s->topic.assign(body.begin() + 3, body.end());
  auto f = formats_.find(s->topic);
  if (f != formats_.end() && resolve(f->second, 0)) s->layout = layout_of(f->second);
  // The same topic and instance again (a log appended after a crash) continues the stream.
  for (auto& existing : subscriptions_) {
    if (existing->topic == s->topic && existing->instance == s->instance) {
      by_id_[id] = existing;
      return;
    }
  }
  if (s->layout) {
    LogStream st;
    st.topic = s->topic;
    st.instance = s->instance;
    st.name = fmt::format("{}[{}]", s->topic, s->instance);
    st.sensors = s->layout->sensors;
    st.units = s->layout->units;
    st.temperature = s->layout->temperature.has_value();
    st.note = s->layout->note;
    if (s->topic == "sensor_mag" && release_ > 0 && release_ < 112) {
      st.note = "calibrated by PX4's driver before logging (before v1.12 the magnetometer drivers apply CAL_MAG*)";
    }
    const bool chosen = wanted && wanted->topic == st.topic && wanted->instance == st.instance;
    s->collector.emplace(std::move(st), chosen);
  }
  subscriptions_.push_back(s);
  by_id_[id] = s;
}

void Parser::data(std::span<const std::uint8_t> body) {
  if (body.size() < 2) return;
  auto it = by_id_.find(little<std::uint16_t>(body.data()));
  if (it == by_id_.end()) return;
  Subscription& s = *it->second;
  if (!s.collector || (wanted && !s.collector->wanted())) return;
  detail::StreamCollector& c = *s.collector;
  const auto payload = body.subspan(2);
  const Layout& l = *s.layout;
  // Microseconds since boot (below 2^52: 142 years, so that nanoseconds fit).
  const auto stamp = u64_at(payload, l.time);
  if (!stamp || *stamp > (std::uint64_t{1} << 52)) {
    c.skip();
    return;
  }
  // PX4's device ids are 32-bit: a field of another type is not one.
  if (l.device_id && l.device_id->type == "uint32_t" && !c.stream().device_id &&
      l.device_id->offset + 4 <= payload.size()) {
    c.stream().device_id = little<std::uint32_t>(payload.data() + l.device_id->offset);
  }
  PerSensor<Eigen::Vector3d> v;
  for (Sensor sensor : l.sensors) {
    for (std::size_t a = 0; a < 3; ++a) {
      const auto value = number_at(payload, l.value[sensor][a], l.index[sensor][a]);
      v[sensor][static_cast<Eigen::Index>(a)] = value ? *value : std::nan("");
    }
  }
  if (l.px4_mag) {
    const bool had = s.correction.has_value();
    if (!s.correction_found) find_correction(s);
    auto& mag = v[Sensor::magnetometer];
    if (s.correction) {
      mag = s.correction->raw(mag);
    } else if (had) {
      c.skip();
      return;
    }
  }
  std::optional<double> temperature;
  if (l.temperature) temperature = number_at(payload, *l.temperature);
  c.add(static_cast<std::int64_t>(*stamp) * 1000, v, temperature, sink);
}

void Parser::finish() {
  for (auto& s : subscriptions_) {
    if (!s->collector) continue;
    s->collector->finish(sink);
    contents.streams.push_back(s->collector->stream());
  }
  std::sort(contents.streams.begin(), contents.streams.end(),
            [](const LogStream& a, const LogStream& b) { return a.name < b.name; });
  if (dropouts_ > 0) {
    contents.warnings.push_back(fmt::format("{}: the logger dropped data {} ({} ms in all)", path_,
                                            dropouts_ == 1 ? std::string("once") : fmt::format("{} times", dropouts_),
                                            dropout_ms_));
  }
}

}  // namespace

bool is_ulog(const std::string& path) { return detail::file_starts_with(path, kMagic); }

Expected<LogContents> inspect_ulog(const std::string& path, const ProgressCallback& progress) {
  return detail::inspect_with<Parser>(path, progress);
}

Status read_ulog(const std::string& path, const LogStream& stream, const LogSink& sink,
                 const ProgressCallback& progress) {
  return detail::read_with<Parser>(path, stream, sink, progress);
}

}  // namespace triax::io
