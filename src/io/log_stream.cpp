#include "triax/io/log_stream.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>

namespace triax::io {

bool LogStream::has(Sensor s) const { return std::find(sensors.begin(), sensors.end(), s) != sensors.end(); }

namespace {

std::string listing(const LogContents& contents) {
  if (contents.streams.empty()) return "none triax reads";
  std::vector<std::string> names;
  for (const LogStream& s : contents.streams) {
    std::vector<std::string> what;
    for (Sensor x : s.sensors) what.emplace_back(to_string(x));
    names.push_back(fmt::format("{} ({}, {} samples)", s.name, fmt::join(what, " + "), s.count));
  }
  return fmt::format("{}", fmt::join(names, ", "));
}

std::string sensor_list(const std::vector<Sensor>& sensors) {
  std::vector<std::string> names;
  for (Sensor s : sensors) names.emplace_back(to_string(s));
  return fmt::format("{}", fmt::join(names, " and "));
}

}  // namespace

const LogStream* find_stream(const LogContents& contents, const StreamRequest& request, Error* why) {
  const auto holds_all = [&](const LogStream& s) {
    return std::all_of(request.needed.begin(), request.needed.end(), [&](Sensor x) { return s.has(x); });
  };
  if (!request.name.empty()) {
    std::string topic = request.name;
    int instance = request.instance;
    if (const auto open = topic.find('['); open != std::string::npos && topic.back() == ']') {
      int n = -1;
      const auto [end, ec] = std::from_chars(topic.data() + open + 1, topic.data() + topic.size() - 1, n);
      if (ec != std::errc() || end != topic.data() + topic.size() - 1 || n < 0) {
        *why = (Message{} << mention("LoadOptions::stream", request.name)
                          << ": expected NAME or NAME[N] with N an instance number")
                   .error(ErrorCode::invalid_option);
        return nullptr;
      }
      if (instance >= 0 && instance != n) {
        *why = (Message{} << mention("LoadOptions::stream", request.name) << fmt::format(" names instance {}, ", n)
                          << mention("LoadOptions::instance", std::to_string(instance)))
                   .error(ErrorCode::invalid_option);
        return nullptr;
      }
      instance = n;
      topic.resize(open);
    }
    if (instance < 0) instance = 0;
    for (const LogStream& s : contents.streams) {
      if (s.topic != topic || s.instance != instance) continue;
      if (!holds_all(s)) {
        *why = Error{fmt::format("{}: stream {} holds the {}, not the {}", contents.path, s.name,
                                 sensor_list(s.sensors), sensor_list(request.needed))};
        return nullptr;
      }
      if (s.count == 0) {
        *why = Error{fmt::format("{}: stream {} has no samples", contents.path, s.name)};
        return nullptr;
      }
      return &s;
    }
    *why =
        Error{fmt::format("{}: no stream {}[{}]; the log has: {}", contents.path, topic, instance, listing(contents))};
    return nullptr;
  }
  const LogStream* best = nullptr;
  for (const LogStream& s : contents.streams) {
    if (s.count < 2 || !holds_all(s)) continue;
    if (!best || s.rate_hz > best->rate_hz || (s.rate_hz == best->rate_hz && s.count > best->count)) best = &s;
  }
  if (!best) {
    *why = Error{fmt::format("{}: no stream holds the {}; the log has: {}", contents.path, sensor_list(request.needed),
                             listing(contents))};
  }
  return best;
}

const LogStream* magnetometer_beside(const LogContents& contents, const LogStream& imu) {
  const auto calibrated = [](const LogStream& s) { return s.note.rfind("calibrated", 0) == 0; };
  const LogStream* best = nullptr;
  for (const LogStream& s : contents.streams) {
    if (!s.has(Sensor::magnetometer) || s.count < 2 || calibrated(s) != calibrated(imu)) continue;
    if (!best || s.rate_hz > best->rate_hz) best = &s;
  }
  return best;
}

}  // namespace triax::io
