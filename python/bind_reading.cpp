// Reading: Recording, read and inspect, as the CLI reads files and logs.
#include "binding.hpp"
#include "triax/core/version.hpp"
#include "triax/fit/imu_calibration.hpp"
#include "triax/fit/thermal_fit.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/log_file.hpp"
#include "triax/noise/allan_curve.hpp"
#include "triax/noise/noise_fit.hpp"
#include "triax/quality/residuals.hpp"

namespace triax::python {

void bind_reading(py::module_& m) {
  py::class_<io::Recording>(m, "Recording", "Sensors read from a file, in the file's units.")
      .def_readonly("path", &io::Recording::path)
      .def_readonly("rate", &io::Recording::rate_hz)
      .def_property_readonly("t",
                             [](const io::Recording& r) -> std::optional<py::array_t<double>> {
                               if (r.t_ns.empty()) return std::nullopt;
                               py::array_t<double> t(static_cast<py::ssize_t>(r.t_ns.size()));
                               for (std::size_t i = 0; i < r.t_ns.size(); ++i) {
                                 t.mutable_data()[i] = static_cast<double>(r.t_ns[i]) * 1e-9;
                               }
                               return t;
                             })
      .def_property_readonly("accel",
                             [](const io::Recording& r) -> std::optional<py::array_t<double>> {
                               if (!r.has(Sensor::accelerometer)) return std::nullopt;
                               return to_array(r[Sensor::accelerometer]);
                             })
      .def_property_readonly("gyro",
                             [](const io::Recording& r) -> std::optional<py::array_t<double>> {
                               if (!r.has(Sensor::gyroscope)) return std::nullopt;
                               return to_array(r[Sensor::gyroscope]);
                             })
      .def_property_readonly("mag",
                             [](const io::Recording& r) -> std::optional<py::array_t<double>> {
                               if (!r.has(Sensor::magnetometer)) return std::nullopt;
                               return to_array(r[Sensor::magnetometer]);
                             })
      .def_property_readonly("temperature", [](const io::Recording& r) -> std::optional<py::array_t<double>> {
        if (r.temperature.empty()) return std::nullopt;
        py::array_t<double> t(static_cast<py::ssize_t>(r.temperature.size()));
        std::copy(r.temperature.begin(), r.temperature.end(), t.mutable_data());
        return t;
      });

  m.def(
      "read",
      [](const std::string& path, const std::string& columns, std::size_t skip_lines, double rate,
         const std::string& time_unit, const std::string& stream, int instance) {
        io::LoadOptions o;
        o.columns = columns;
        o.skip_lines = skip_lines;
        o.rate_hz = rate;
        const auto unit = io::time_unit_from_string(time_unit);
        if (!unit) throw py::value_error(fmt::format("time_unit {}: expected s, ms, us or ns", time_unit));
        o.time_unit = *unit;
        o.stream = stream;
        o.instance = instance;
        std::vector<std::string> warnings;
        o.warning = [&](const std::string& w) { warnings.push_back(w); };
        auto rec = unwrap(without_gil([&] { return io::load_recording(path, o); }));
        for (const auto& w : warnings) {
          if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
        }
        return rec;
      },
      py::arg("path"), py::arg("columns") = "", py::arg("skip_lines") = 0, py::arg("rate") = 0.0,
      py::arg("time_unit") = "s", py::arg("stream") = "", py::arg("instance") = -1,
      "Reads a CSV/TSV/whitespace recording or a flight log's stream (as the CLI does); a log's "
      "warnings (damage read past, samples skipped) as UserWarning.");

  m.def(
      "inspect",
      [](const std::string& path) {
        const io::LogContents c = unwrap(without_gil([&] { return io::inspect_log(path); }));
        py::dict d;
        d["format"] = c.format;
        d["description"] = c.description;
        py::list streams;
        for (const io::LogStream& s : c.streams) {
          py::dict x;
          x["name"] = s.name;
          x["topic"] = s.topic;
          x["instance"] = s.instance;
          py::dict sensors;
          for (Sensor k : s.sensors) sensors[py::str(std::string(to_string(k)))] = s.units[k];
          x["sensors"] = sensors;
          x["temperature"] = s.temperature;
          x["device_id"] = s.device_id ? py::object(py::int_(*s.device_id)) : py::object(py::none());
          x["samples"] = s.count;
          x["skipped"] = s.skipped;
          x["first_s"] = static_cast<double>(s.first_ns) * 1e-9;
          x["last_s"] = static_cast<double>(s.last_ns) * 1e-9;
          x["rate"] = s.rate_hz;
          x["note"] = s.note;
          streams.append(x);
        }
        d["streams"] = streams;
        py::dict parameters;
        for (const io::LogParameter& p : c.parameters) parameters[py::str(p.name)] = p.value;
        d["parameters"] = parameters;
        d["warnings"] = c.warnings;
        return d;
      },
      py::arg("path"),
      "The streams, parameters and warnings of a flight log (ULog, DataFlash, ROS 1 bag, ROS 2 bag, MCAP), as triax "
      "inspect.");
}

}  // namespace triax::python
