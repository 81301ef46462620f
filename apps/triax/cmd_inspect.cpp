// triax inspect LOG [--json]: the streams a log holds, so a user knows what to ask for.
#include <fmt/format.h>

#include <algorithm>
#include <memory>

#include "cli_common.hpp"
#include "triax/io/log_file.hpp"

namespace triax::cli {
namespace {

std::string sensors_text(const io::LogStream& s) {
  std::string out;
  for (Sensor x : s.sensors) {
    if (!out.empty()) out += " + ";
    out += fmt::format("{} ({})", to_string(x), s.units[x]);
  }
  if (s.temperature) out += out.empty() ? "temperature (deg C)" : " + temperature (deg C)";
  return out;
}

nlohmann::json stream_json(const io::LogStream& s) {
  nlohmann::json j;
  j["name"] = s.name;
  j["topic"] = s.topic;
  j["instance"] = s.instance;
  nlohmann::json sensors = nlohmann::json::object();
  for (Sensor x : s.sensors) sensors[std::string(to_string(x))] = s.units[x];
  j["sensors"] = sensors;
  j["temperature"] = s.temperature;
  j["device_id"] = s.device_id ? nlohmann::json(*s.device_id) : nlohmann::json();
  j["samples"] = s.count;
  j["skipped"] = s.skipped;
  j["first_s"] = static_cast<double>(s.first_ns) * 1e-9;
  j["last_s"] = static_cast<double>(s.last_ns) * 1e-9;
  j["rate_hz"] = s.rate_hz;
  j["note"] = s.note;
  return j;
}

}  // namespace

Command add_inspect_command(CLI::App& root) {
  struct Flags {
    std::string input;
    bool json = false;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand(
      "inspect", fmt::format("List the sensor streams of a flight log or bag ({})", io::kLogFormats));
  app->footer(
      "Every command reads a log's stream: name it with --stream NAME[N] (default: the fastest holding the sensors "
      "the command needs).\nExample: triax inspect flight.ulg");
  app->add_option("LOG", f->input, "Flight log or bag (.ulg, .bin, .bag, a ROS 2 bag folder, .db3, .mcap)")->required();
  app->add_flag("--json", f->json, "Print JSON instead of a table");
  return {app, [f]() -> int {
            auto contents = [&] {
              ProgressLine line(f->input);
              return io::inspect_log(f->input, line.callback());
            }();
            if (!contents) return fail(contents.error());
            for (const auto& w : contents->warnings) warn(w);
            if (f->json) {
              nlohmann::json j;
              j["file"] = f->input;
              j["format"] = contents->format;
              j["description"] = contents->description;
              j["streams"] = nlohmann::json::array();
              for (const auto& s : contents->streams) j["streams"].push_back(stream_json(s));
              nlohmann::json parameters = nlohmann::json::object();
              for (const auto& p : contents->parameters) parameters[p.name] = p.value;
              j["parameters"] = parameters;
              j["warnings"] = contents->warnings;
              fmt::print(out_stream(), "{}\n", j.dump(2));
              return kExitOk;
            }
            fmt::print(out_stream(), "{}: {}", f->input, contents->format);
            for (const auto& d : contents->description) fmt::print(out_stream(), ", {}", d);
            fmt::print(out_stream(), "\n{} parameters; {} streams triax reads:\n", contents->parameters.size(),
                       contents->streams.size());
            fmt::print(out_stream(), "  {:<26} {:>8} {:>10} {:>12} {:>12}  {}\n", "stream", "samples", "rate Hz",
                       "first s", "last s", "holds");
            for (const auto& s : contents->streams) {
              fmt::print(
                  out_stream(), "  {:<26} {:>8} {:>10.4g} {:>12.6f} {:>12.6f}  {}{}{}\n", s.name, s.count, s.rate_hz,
                  static_cast<double>(s.first_ns) * 1e-9, static_cast<double>(s.last_ns) * 1e-9, sensors_text(s),
                  s.device_id ? fmt::format(", device id {}", *s.device_id) : "",
                  s.skipped > 0 ? fmt::format(" ({} skipped: not finite, or a stamp not advancing)", s.skipped) : "");
            }
            std::vector<std::string> notes;
            for (const auto& s : contents->streams) {
              const std::string line = fmt::format("{}: {}", s.topic, s.note);
              if (!s.note.empty() && std::find(notes.begin(), notes.end(), line) == notes.end()) notes.push_back(line);
            }
            for (const auto& n : notes) fmt::print(out_stream(), "  {}\n", n);
            return kExitOk;
          }};
}

}  // namespace triax::cli
