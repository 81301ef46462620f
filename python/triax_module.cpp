// Python bindings: numpy arrays in, the library's results out. Every library Error
// becomes a ValueError with the CLI's message; long fits run without the GIL.
#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <optional>

#include "output_streams.hpp"
#if TRIAX_WITH_REPORT
#include "report_assets.hpp"
#endif
#include "run_cli.hpp"
#include "triax/core/version.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/fit/imu_calibration.hpp"
#include "triax/fit/thermal_fit.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/log_file.hpp"
#include "triax/io/recording.hpp"
#include "triax/noise/allan_curve.hpp"
#include "triax/noise/noise_fit.hpp"
#include "triax/quality/residuals.hpp"
#include "triax/static/static_detector.hpp"

namespace py = pybind11;

namespace triax::python {
namespace {

template <class T>
T unwrap(Expected<T> e) {
  if (!e) throw py::value_error(e.error().message);
  return std::move(*e);
}

// An (N, 3) array seen as samples: float64 C-order is viewed in place, anything else
// (float32, Fortran order, a list) is converted once.
class SampleArray {
 public:
  SampleArray(const py::handle& obj, const char* name) {
    py::array any = py::array::ensure(obj);
    if (!any) throw py::value_error(fmt::format("{}: expected an array of shape (N, 3)", name));
    if (any.ndim() != 2 || any.shape(1) != 3) {
      std::string shape;
      for (py::ssize_t d = 0; d < any.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(any.shape(d));
      throw py::value_error(fmt::format("{}: expected shape (N, 3), got ({})", name, shape));
    }
    if (!(any.dtype().kind() == 'f' || any.dtype().kind() == 'i' || any.dtype().kind() == 'u')) {
      throw py::value_error(fmt::format("{}: expected numbers, got dtype {}", name, std::string(py::str(any.dtype()))));
    }
    array_ = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(any);
    if (!array_) throw py::value_error(fmt::format("{}: cannot be read as float64", name));
    const auto n = static_cast<std::size_t>(array_.shape(0));
    const double* data = array_.data();
    for (std::size_t i = 0; i < 3 * n; ++i) {
      if (!std::isfinite(data[i])) {
        throw py::value_error(
            fmt::format("{}: row {} column {} is {}, expected finite numbers", name, i / 3, i % 3, data[i]));
      }
    }
  }
  Eigen::Map<const Eigen::Matrix3Xd> view() const {
    return {array_.data(), 3, static_cast<Eigen::Index>(array_.shape(0))};
  }
  std::size_t rows() const { return static_cast<std::size_t>(array_.shape(0)); }

 private:
  py::array_t<double, py::array::c_style | py::array::forcecast> array_;
};

py::array_t<double> to_array(const Eigen::Matrix3Xd& x) {
  py::array_t<double> out({static_cast<py::ssize_t>(x.cols()), py::ssize_t{3}});
  std::copy(x.data(), x.data() + x.size(), out.mutable_data());
  return out;
}

io::Recording recording_of(std::initializer_list<std::pair<Sensor, const SampleArray*>> sensors, double rate) {
  io::Recording rec;
  rec.path = "array";
  rec.rate_hz = rate;
  std::size_t n = 0;
  for (const auto& [sensor, array] : sensors) {
    if (!array) continue;
    if (n && array->rows() != n) throw py::value_error("the arrays must have the same number of rows");
    n = array->rows();
    rec.sensors[static_cast<int>(sensor)] = Eigen::Matrix3Xd(array->view());
  }
  return rec;
}

Method method_of(const std::string& name) {
  const auto m = method_from_string(name);
  if (!m)
    throw py::value_error(
        fmt::format("method {}: expected auto, bias, six-position, norm, li, merayo, frosio or ml", name));
  return *m;
}

StaticOptions still_of(double min_static, double window, double threshold) {
  StaticOptions o;
  o.min_static_s = min_static;
  o.window_s = window;
  o.threshold_factor = threshold;
  return o;
}

// Runs `work` without the GIL (other Python threads go on meanwhile).
template <class Work>
auto without_gil(Work&& work) {
  py::gil_scoped_release release;
  return work();
}

Calibration run_calibration(const io::Recording& rec, Sensor sensor, const CalibrateOptions& co) {
  return unwrap(without_gil([&] { return calibrate(rec, sensor, co); })).calibration;
}

std::optional<py::array_t<double>> optional_matrix(const std::optional<Eigen::Matrix3d>& m) {
  if (!m) return std::nullopt;
  return py::array_t<double>(py::cast(*m));
}

}  // namespace
}  // namespace triax::python

PYBIND11_MODULE(_triax, m) {
  using namespace triax;
  using namespace triax::python;
  m.doc() = "triax: IMU calibration without extra equipment. Convention: x_hat = A (x_m - b).";
  m.attr("__version__") = kVersion;
  m.attr("CONVENTION") = kConvention;

  py::class_<Calibration>(m, "Calibration", "One sensor's calibration: x_hat = A (x_m - b).")
      .def_property_readonly("sensor", [](const Calibration& c) { return std::string(to_string(c.sensor)); })
      .def_property_readonly(
          "A", [](const Calibration& c) { return Eigen::Matrix3d(c.A); }, "3x3 matrix A")
      .def_property_readonly(
          "b", [](const Calibration& c) { return Eigen::Vector3d(c.b); }, "offset b, input units")
      .def_property_readonly(
          "A_std", [](const Calibration& c) { return optional_matrix(c.A_std); }, "standard errors of A, or None")
      .def_property_readonly(
          "b_std", [](const Calibration& c) -> std::optional<Eigen::Vector3d> { return c.b_std; },
          "standard errors of b, or None")
      .def_readonly("method", &Calibration::method)
      .def_readonly("reference", &Calibration::reference, "expected |x_hat| (gravity or field)")
      .def_readonly("reference_estimated", &Calibration::reference_estimated)
      .def_readonly("unit", &Calibration::unit)
      .def_readonly("samples", &Calibration::samples)
      .def_readonly("intervals", &Calibration::intervals)
      .def_readonly("centered", &Calibration::centered)
      .def_readonly("warnings", &Calibration::warnings)
      .def_property_readonly(
          "quality",
          [](const Calibration& c) -> py::object {
            if (!c.magnetometer_quality) return py::none();
            const MagnetometerQuality& q = *c.magnetometer_quality;
            py::dict d;
            d["model"] = std::string(to_string(q.model));
            d["model_reason"] = q.model_reason;
            d["loss"] = std::string(to_string(q.loss));
            d["loss_scale"] = q.loss_scale;
            d["samples_seen"] = q.samples_seen;
            d["thinned"] = q.thinned;
            d["screened"] = q.screened;
            d["samples_fitted"] = q.samples_fitted;
            d["downweighted"] = q.downweighted;
            d["residual_sigma"] = q.residual_sigma;
            d["coverage"] = q.coverage;
            d["covered_cells"] = q.covered_cells;
            d["missing_regions"] = q.missing;
            d["heading_error_deg"] = q.heading_error_deg;
            d["heading_error_white_deg"] = q.heading_error_white_deg;
            d["A_std_white"] = optional_matrix(q.A_std_white);
            d["b_std_white"] = q.b_std_white ? py::object(py::cast(Eigen::Vector3d(*q.b_std_white))) : py::none();
            d["jackknife_blocks"] = q.jackknife_blocks;
            d["uncertainty_ratio"] = q.uncertainty_ratio;
            d["residual_correlation_samples"] = q.residual_correlation;
            d["model_error_ratio"] = q.model_error_ratio;
            d["uncertainty_reason"] = q.uncertainty_reason;
            return d;
          },
          "magnetometer ml: model, coverage, thinning, outliers, heading error, the white-noise errors beside the "
          "honest ones (a dict), else None")
      .def_property_readonly("norm_rms_before", [](const Calibration& c) { return c.stats.norm_rms_before; })
      .def_property_readonly("norm_rms_after", [](const Calibration& c) { return c.stats.norm_rms_after; })
      .def(
          "apply",
          [](const Calibration& c, const py::handle& x) {
            const SampleArray a(x, "x");
            return to_array(apply(c, a.view()));
          },
          py::arg("x"), "Calibrated copy of an (N, 3) array.")
      .def(
          "to_json",
          [](const Calibration& c) {
            io::CalibrationFile f;
            f[c.sensor] = c;
            return io::to_json(f);
          },
          "The CAL.json text with this sensor.")
      .def_static(
          "from_json",
          [](const std::string& path, std::optional<std::string> sensor) {
            const io::CalibrationFile f = unwrap(io::read_calibration(path));
            if (sensor) {
              const auto s = sensor_from_string(*sensor);
              if (!s) throw py::value_error(fmt::format("sensor {}: expected accel, gyro or mag", *sensor));
              if (!f[*s]) throw py::value_error(fmt::format("{}: has no {} calibration", path, to_string(*s)));
              return *f[*s];
            }
            std::optional<Calibration> only;
            int count = 0;
            for (const auto& c : f.sensors) {
              if (c) {
                only = c;
                ++count;
              }
            }
            if (count != 1)
              throw py::value_error(fmt::format("{}: holds {} sensors; name one with sensor=", path, count));
            return *only;
          },
          py::arg("path"), py::arg("sensor") = py::none(), "Reads one sensor of a CAL.json file.")
      .def("__repr__", [](const Calibration& c) {
        return fmt::format("<triax.Calibration {} method={} b=[{:.6g}, {:.6g}, {:.6g}]>", to_string(c.sensor), c.method,
                           c.b[0], c.b[1], c.b[2]);
      });

  py::class_<ThermalCalibration>(m, "ThermalCalibration",
                                 "A sensor's bias against temperature: bias(T) = sum_k c_k (clamp(T) - T_ref)^k, "
                                 "subtracted from x_m before b.")
      .def_property_readonly("sensor", [](const ThermalCalibration& t) { return std::string(to_string(t.sensor)); })
      .def_readonly("T_ref", &ThermalCalibration::T_ref)
      .def_readonly("T_min", &ThermalCalibration::T_min)
      .def_readonly("T_max", &ThermalCalibration::T_max)
      .def_readonly("order", &ThermalCalibration::order)
      .def_readonly("order_reason", &ThermalCalibration::order_reason)
      .def_property_readonly(
          "coefficients", [](const ThermalCalibration& t) { return py::cast(t.coefficients); },
          "per axis [c0, c1, ...], input units per deg C^k")
      .def_property_readonly("coefficients_std",
                             [](const ThermalCalibration& t) { return py::cast(t.coefficients_std); })
      .def_readonly("constant_is_bias", &ThermalCalibration::constant_is_bias,
                    "False: c0 holds gravity or the field of the recording's orientation")
      .def_property_readonly("residual_rms",
                             [](const ThermalCalibration& t) { return Eigen::Vector3d(t.residual_rms); })
      .def_readonly("noise_inflation", &ThermalCalibration::noise_inflation)
      .def_property_readonly("hysteresis",
                             [](const ThermalCalibration& t) -> std::optional<Eigen::Vector3d> { return t.hysteresis; })
      .def_readonly("samples", &ThermalCalibration::samples)
      .def_readonly("left_out", &ThermalCalibration::left_out)
      .def_readonly("warnings", &ThermalCalibration::warnings)
      .def(
          "bias_change",
          [](const ThermalCalibration& t, const py::array_t<double, py::array::forcecast>& T) {
            const auto n = static_cast<Eigen::Index>(T.size());
            Eigen::Matrix3Xd out(3, n);
            for (Eigen::Index i = 0; i < n; ++i) out.col(i) = t.bias_change(T.data()[i]);
            return to_array(out);
          },
          py::arg("T"), "bias(T) - bias(T_ref) at each temperature: an (N, 3) array")
      .def(
          "to_json",
          [](const ThermalCalibration& t) {
            io::CalibrationFile f;
            f.thermal[static_cast<int>(t.sensor)] = t;
            return io::to_json(f);
          },
          "The CAL.json text with this thermal calibration.")
      .def("__repr__", [](const ThermalCalibration& t) {
        return fmt::format("<triax.ThermalCalibration {} order={} T={:.1f}..{:.1f} deg C>", to_string(t.sensor),
                           t.order, t.T_min, t.T_max);
      });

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
          for (Sensor k : s.sensors) sensors[py::str(std::string(to_string(k)))] = s.units[static_cast<std::size_t>(k)];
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

  m.def(
      "static_intervals",
      [](const py::handle& acc, double rate, const py::handle& gyro, double min_static, double window,
         double threshold) {
        const SampleArray a(acc, "acc");
        std::optional<SampleArray> g;
        if (!gyro.is_none()) g.emplace(gyro, "gyro");
        const io::Recording rec =
            recording_of({{Sensor::accelerometer, &a}, {Sensor::gyroscope, g ? &*g : nullptr}}, rate);
        const StaticDetection det = unwrap(detect_static(rec, still_of(min_static, window, threshold)));
        py::list out;
        for (const auto& iv : det.intervals) {
          py::dict d;
          d["begin"] = iv.begin;
          d["end"] = iv.end;
          d["samples"] = iv.size();
          d["mean"] = Eigen::Vector3d(*iv.mean[0]);
          out.append(d);
        }
        return out;
      },
      py::arg("acc"), py::arg("rate"), py::arg("gyro") = py::none(), py::arg("min_static") = 1.0,
      py::arg("window") = 0.5, py::arg("threshold") = 4.0,
      "Still intervals [begin, end) (sample indices) with their mean accelerometer reading.");

  m.def(
      "calibrate_accel",
      [](const py::handle& acc, double rate, const std::string& method, double gravity, bool center,
         const py::handle& gyro, double min_static) {
        const SampleArray a(acc, "acc");
        std::optional<SampleArray> g;
        if (!gyro.is_none()) g.emplace(gyro, "gyro");
        const io::Recording rec =
            recording_of({{Sensor::accelerometer, &a}, {Sensor::gyroscope, g ? &*g : nullptr}}, rate);
        CalibrateOptions co;
        co.method = method_of(method);
        co.fit.center = center;
        co.fit.reference = gravity;
        co.still.min_static_s = min_static;
        return run_calibration(rec, Sensor::accelerometer, co);
      },
      py::arg("acc"), py::arg("rate"), py::arg("method") = "auto", py::arg("gravity") = 1.0, py::arg("center") = true,
      py::arg("gyro") = py::none(), py::arg("min_static") = 1.0,
      "Accelerometer: six-position, norm, li, merayo or frosio on the still intervals.");

  m.def(
      "calibrate_gyro",
      [](const py::handle& gyro, double rate, const py::handle& acc, double min_static) {
        const SampleArray g(gyro, "gyro");
        std::optional<SampleArray> a;
        if (!acc.is_none()) a.emplace(acc, "acc");
        const io::Recording rec =
            recording_of({{Sensor::gyroscope, &g}, {Sensor::accelerometer, a ? &*a : nullptr}}, rate);
        CalibrateOptions co;
        co.still.min_static_s = min_static;
        return run_calibration(rec, Sensor::gyroscope, co);
      },
      py::arg("gyro"), py::arg("rate"), py::arg("acc") = py::none(), py::arg("min_static") = 1.0,
      "Gyroscope bias: the mean of the still samples.");

  m.def(
      "calibrate_mag",
      [](const py::handle& mag, const std::string& method, double field, bool center, const std::string& model,
         const std::string& loss) {
        const SampleArray x(mag, "mag");
        FitOptions fit;
        fit.center = center;
        fit.reference = field;
        fit.unit = field > 0 ? "units of field" : "input units";
        const Method chosen = method_of(method);
        MagCalibratorOptions trusted;
        if (!set_mag_model(trusted, model)) {
          throw py::value_error("model \"" + model + "\": expected auto, hard, diagonal, full or planar");
        }
        const auto l = robust_loss_from_string(loss);
        if (!l) throw py::value_error("loss \"" + loss + "\": expected none, huber or cauchy");
        trusted.loss = *l;
        return unwrap(without_gil([&] { return calibrate_magnetometer(x.view(), chosen, fit, trusted); }));
      },
      py::arg("mag"), py::arg("method") = "auto", py::arg("field") = 0.0, py::arg("center") = true,
      py::arg("model") = "auto", py::arg("loss") = "huber",
      "Magnetometer calibration. auto/ml: li refined by maximum likelihood with model choice (model: auto, hard, "
      "diagonal, full; planar for turns about the vertical only: the horizontal field), robust loss (huber, cauchy, "
      "none), thinning, coverage, bounds and standard errors (see "
      "Calibration.quality); li, merayo, frosio: the paper's fits over all samples. field 0 estimates it.");

  m.def(
      "calibrate_imu",
      [](const py::handle& acc, const py::handle& gyro, double rate, const py::handle& mag, double gravity,
         double field, double init_static, double mag_rate) {
        const SampleArray a(acc, "acc"), g(gyro, "gyro");
        std::optional<SampleArray> h;
        if (!mag.is_none()) h.emplace(mag, "mag");
        if (!(rate > 0)) throw py::value_error("rate must be > 0 Hz");
        if (!(mag_rate >= 0)) throw py::value_error("mag_rate must be > 0 Hz (or 0: the rate of the others)");
        // A magnetometer at a rate of its own stays apart, both on clocks starting at 0.
        const bool apart = h && mag_rate > 0;
        const auto stamps = [](io::Recording& r, double hz) {
          for (std::size_t i = 0; i < r.size(); ++i) r.t_ns.push_back(std::llround(static_cast<double>(i) * 1e9 / hz));
        };
        io::Recording rec = recording_of(
            {{Sensor::accelerometer, &a}, {Sensor::gyroscope, &g}, {Sensor::magnetometer, h && !apart ? &*h : nullptr}},
            rate);
        std::optional<io::Recording> own_mag;
        if (apart) {
          stamps(rec, rate);
          own_mag = recording_of({{Sensor::magnetometer, &*h}}, mag_rate);
          stamps(*own_mag, mag_rate);
        }
        ImuOptions o;
        o.gravity = gravity;
        o.accel_unit = gravity == 1.0 ? "g" : "gravity units";
        o.init_static_s = init_static;
        o.magnetometer.fit.reference = field;
        o.magnetometer.fit.unit = field > 0 ? "units of field" : "input units";
        const ImuCalibration cal =
            unwrap(without_gil([&] { return calibrate_imu(rec, o, own_mag ? &*own_mag : nullptr); }));
        py::dict out;
        out["accel"] = cal.accelerometer;
        out["gyro"] = cal.gyroscope;
        out["mag"] = cal.magnetometer ? py::cast(*cal.magnetometer) : py::none();
        out["threshold_factor"] = cal.threshold_factor;
        out["poses"] = cal.poses.size();
        out["dip_deg"] = cal.alignment ? py::cast(cal.alignment->dip_deg) : py::none();
        out["warnings"] = cal.warnings;
        return out;
      },
      py::arg("acc"), py::arg("gyro"), py::arg("rate"), py::arg("mag") = py::none(), py::arg("gravity") = 1.0,
      py::arg("field") = 0.0, py::arg("init_static") = 0.0, py::arg("mag_rate") = 0.0,
      "All sensors from one multi-pose recording (initial rest, 12 or more still poses), as `triax calibrate imu`: "
      "a dict with accel, gyro, mag (Calibration or None), threshold_factor, poses, dip_deg, warnings. mag_rate: "
      "the magnetometer's own rate when it was sampled apart (its rows then need not match; both start at t = 0), "
      "as `calibrate imu --mag`.");

  m.def(
      "calibrate_thermal",
      [](const py::array_t<double, py::array::forcecast>& temperature, double rate, const py::handle& acc,
         const py::handle& gyro, const py::handle& mag, const std::string& order,
         std::optional<double> reference_temperature, double min_static) {
        std::optional<SampleArray> a, g, h;
        if (!acc.is_none()) a.emplace(acc, "acc");
        if (!gyro.is_none()) g.emplace(gyro, "gyro");
        if (!mag.is_none()) h.emplace(mag, "mag");
        io::Recording rec = recording_of({{Sensor::accelerometer, a ? &*a : nullptr},
                                          {Sensor::gyroscope, g ? &*g : nullptr},
                                          {Sensor::magnetometer, h ? &*h : nullptr}},
                                         rate);
        if (rec.size() == 0) throw py::value_error("give acc, gyro or mag: (N, 3) arrays");
        if (static_cast<std::size_t>(temperature.size()) != rec.size()) {
          throw py::value_error(fmt::format("temperature: {} values for {} rows", temperature.size(), rec.size()));
        }
        rec.temperature.assign(temperature.data(), temperature.data() + temperature.size());
        ThermalOptions o;
        o.still.min_static_s = min_static;
        o.reference_temperature = reference_temperature;
        if (order != "auto") {
          if (order.size() != 1 || order[0] < '1' || order[0] > '3') {
            throw py::value_error(fmt::format("order {}: expected auto, 1, 2 or 3", order));
          }
          o.order = order[0] - '0';
        }
        std::vector<Sensor> sensors;
        for (Sensor s : kAllSensors) {
          if (rec.has(s)) sensors.push_back(s);
        }
        const ThermalFit fit = unwrap(without_gil([&] { return fit_thermal(rec, sensors, o); }));
        py::dict out;
        out["accel"] = py::none();
        out["gyro"] = py::none();
        out["mag"] = py::none();
        for (const ThermalCalibration& t : fit.sensors) {
          out[t.sensor == Sensor::accelerometer ? "accel" : t.sensor == Sensor::gyroscope ? "gyro" : "mag"] = t;
        }
        out["still_samples"] = fit.still_samples;
        out["moving_samples"] = fit.moving_samples;
        return out;
      },
      py::arg("temperature"), py::arg("rate"), py::arg("acc") = py::none(), py::arg("gyro") = py::none(),
      py::arg("mag") = py::none(), py::arg("order") = "auto", py::arg("reference_temperature") = py::none(),
      py::arg("min_static") = 1.0,
      "Bias against temperature from a still warm-up or cool-down, as `triax calibrate thermal`: a dict with "
      "accel, gyro, mag (ThermalCalibration or None), still_samples, moving_samples. temperature: deg C per row.");

  m.def(
      "allan",
      [](const py::handle& x, double rate, int per_decade, std::size_t max_factor) {
        const SampleArray a(x, "x");
        const io::Recording rec = recording_of({{Sensor::gyroscope, &a}}, rate);
        AllanOptions o;
        o.per_decade = per_decade;
        o.max_factor = max_factor;
        const AllanCurve c = unwrap(without_gil([&] { return allan_of_recording(rec, Sensor::gyroscope, o); }));
        py::dict out;
        out["tau"] = c.tau;
        out["m"] = c.m;
        out["pairs"] = c.pairs;
        py::list adev, params;
        for (int k = 0; k < 3; ++k) {
          adev.append(py::array_t<double>(py::cast(c.adev[static_cast<std::size_t>(k)])));
          py::dict axis;
          const NoiseFit fit = fit_noise(c.tau, c.adev[static_cast<std::size_t>(k)], c.m, c.samples);
          const auto maybe = [](const std::optional<double>& v) { return v ? py::object(py::float_(*v)) : py::none(); };
          py::dict conventional;
          conventional["white_noise"] = maybe(fit.conventional.white_noise);
          conventional["bias_instability"] = maybe(fit.conventional.bias_instability);
          conventional["bias_instability_tau_s"] = maybe(fit.conventional.bias_instability_tau_s);
          conventional["rate_random_walk"] = maybe(fit.conventional.rate_random_walk);
          axis["conventional"] = conventional;
          axis["filtered_to_s"] = fit.filtered_to_s;
          axis["fit_region_s"] = py::make_tuple(fit.fit_from_s, fit.fit_to_s);
          py::list unexplained;
          for (const UnexplainedRange& r : fit.goodness.unexplained)
            unexplained.append(py::make_tuple(r.tau_from, r.tau_to));
          axis["goodness_of_fit"] =
              py::dict(py::arg("chi_square") = fit.goodness.chi_square, py::arg("dof") = fit.goodness.dof,
                       py::arg("p_value") = fit.goodness.p_value, py::arg("unexplained") = unexplained);
          for (const NoiseParameter& p : fit.parameters) {
            py::dict e;
            e["present"] = p.present;
            e["value"] = p.value;
            e["ci95"] = py::make_tuple(p.lower, p.upper);
            e["region_s"] = py::make_tuple(p.tau_from, p.tau_to);
            axis[py::str(std::string(to_string(p.term)))] = e;
          }
          params.append(axis);
        }
        out["adev"] = adev;
        out["parameters"] = params;
        return out;
      },
      py::arg("x"), py::arg("rate"), py::arg("per_decade") = 10, py::arg("max_factor") = 0,
      "Overlapping Allan deviation of each column, with the IEEE 952 noise terms.");

  m.def(
      "run_command",
      [](const std::vector<std::string>& args) {
        std::string out, err;
        const int status = without_gil([&] {
          cli::CapturedOutput captured;
          const int code = cli::run_cli(args);
          out = captured.out();
          err = captured.err();
          return code;
        });
        return py::make_tuple(status, out, err);
      },
      py::arg("args"),
      "Runs a triax command in this process, as `triax ARGS...` would: (exit status, what it printed, its messages). "
      "The same code as the executable, so the same outputs to the last bit; without the GIL.");

#if TRIAX_WITH_REPORT
  m.def(
      "report_assets",
      [] {
        py::dict a;
        a["uplot_version"] = cli::assets::kUplotVersion;
        a["uplot_js"] = cli::assets::kUplotJs;
        a["uplot_css"] = cli::assets::kUplotCss;
        a["report_css"] = cli::assets::kReportCss;
        return a;
      },
      "The report's plotting library and style sheet (uPlot, vendored at build time), for pages made in Python.");
#endif
}
