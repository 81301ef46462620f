// The result classes: Calibration and ThermalCalibration.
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

void bind_results(py::module_& m) {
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
      .def_property_readonly(
          "turn_misfit_rad",
          [](const Calibration& c) -> py::object {
            if (!c.stats.turn_misfit) return py::none();
            return py::make_tuple(c.stats.turn_misfit->before_rad, c.stats.turn_misfit->after_rad);
          },
          "the gyroscope from turns: the RMS gravity-direction misfit (before, after) in rad, else None")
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
}

}  // namespace triax::python
