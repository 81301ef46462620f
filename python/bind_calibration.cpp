// Calibration: still intervals and every sensor's calibration, on numpy arrays.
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

void bind_calibration(py::module_& m) {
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
        return det.intervals;
      },
      py::arg("acc"), py::arg("rate"), py::arg("gyro") = py::none(), py::arg("min_static") = 1.0,
      py::arg("window") = 0.5, py::arg("threshold") = 4.0,
      "Still intervals (StaticInterval: [begin, end) sample indices, samples, the mean accelerometer reading).");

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
        return unwrap(without_gil([&] { return calibrate_imu(rec, o, own_mag ? &*own_mag : nullptr); }));
      },
      py::arg("acc"), py::arg("gyro"), py::arg("rate"), py::arg("mag") = py::none(), py::arg("gravity") = 1.0,
      py::arg("field") = 0.0, py::arg("init_static") = 0.0, py::arg("mag_rate") = 0.0,
      "All sensors from one multi-pose recording (initial rest, 12 or more still poses), as `triax calibrate imu`: "
      "an ImuCalibration: accel, gyro, mag (Calibration or None), threshold_factor, poses, dip_deg, warnings. "
      "mag_rate: "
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
        return unwrap(without_gil([&] { return fit_thermal(rec, sensors, o); }));
      },
      py::arg("temperature"), py::arg("rate"), py::arg("acc") = py::none(), py::arg("gyro") = py::none(),
      py::arg("mag") = py::none(), py::arg("order") = "auto", py::arg("reference_temperature") = py::none(),
      py::arg("min_static") = 1.0,
      "Bias against temperature from a still warm-up or cool-down, as `triax calibrate thermal`: a ThermalFit "
      "with accel, gyro, mag (ThermalCalibration or None), still_samples, moving_samples. temperature: deg C per row.");
}

}  // namespace triax::python
