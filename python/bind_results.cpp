// The result classes: Calibration (with its MagnetometerQuality), ThermalCalibration, and the
// results of static_intervals, calibrate_imu and calibrate_thermal.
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
namespace {

std::optional<ThermalCalibration> thermal_of(const ThermalFit& fit, Sensor s) {
  for (const ThermalCalibration& t : fit.sensors) {
    if (t.sensor == s) return t;
  }
  return std::nullopt;
}

}  // namespace

void bind_results(py::module_& m) {
  // Before Calibration, whose quality it is.
  result_class<MagnetometerQuality>(m, "MagnetometerQuality",
                                    "How a magnetometer calibration was made and how far to trust it.")
      .def_property_readonly("model", [](const MagnetometerQuality& q) { return std::string(to_string(q.model)); })
      .def_readonly("model_reason", &MagnetometerQuality::model_reason)
      .def_property_readonly("loss", [](const MagnetometerQuality& q) { return std::string(to_string(q.loss)); })
      .def_readonly("loss_scale", &MagnetometerQuality::loss_scale)
      .def_readonly("samples_seen", &MagnetometerQuality::samples_seen)
      .def_readonly("thinned", &MagnetometerQuality::thinned)
      .def_readonly("screened", &MagnetometerQuality::screened)
      .def_readonly("samples_fitted", &MagnetometerQuality::samples_fitted)
      .def_readonly("downweighted", &MagnetometerQuality::downweighted)
      .def_readonly("residual_sigma", &MagnetometerQuality::residual_sigma)
      .def_readonly("coverage", &MagnetometerQuality::coverage, "share of the sphere's direction cells reached")
      .def_readonly("covered_cells", &MagnetometerQuality::covered_cells)
      .def_readonly("missing_regions", &MagnetometerQuality::missing)
      .def_readonly("heading_error_deg", &MagnetometerQuality::heading_error_deg)
      .def_readonly("heading_error_white_deg", &MagnetometerQuality::heading_error_white_deg)
      .def_property_readonly("A_std_white", [](const MagnetometerQuality& q) { return optional_matrix(q.A_std_white); })
      .def_property_readonly(
          "b_std_white", [](const MagnetometerQuality& q) -> std::optional<Eigen::Vector3d> { return q.b_std_white; })
      .def_readonly("jackknife_blocks", &MagnetometerQuality::jackknife_blocks)
      .def_readonly("uncertainty_ratio", &MagnetometerQuality::uncertainty_ratio)
      .def_readonly("residual_correlation_samples", &MagnetometerQuality::residual_correlation)
      .def_readonly("model_error_ratio", &MagnetometerQuality::model_error_ratio)
      .def_readonly("uncertainty_reason", &MagnetometerQuality::uncertainty_reason)
      .def("__repr__", [](const MagnetometerQuality& q) {
        return fmt::format("<triax.MagnetometerQuality model={} coverage={:.2f} heading_error_deg={:.3g}>",
                           to_string(q.model), q.coverage, q.heading_error_deg);
      });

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
          "quality", [](const Calibration& c) { return c.magnetometer_quality; },
          "the magnetometer's (MagnetometerQuality: model, coverage, thinning, outliers, heading error, the "
          "white-noise errors beside the honest ones), else None")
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
            f.thermal[t.sensor] = t;
            return io::to_json(f);
          },
          "The CAL.json text with this thermal calibration.")
      .def("__repr__", [](const ThermalCalibration& t) {
        return fmt::format("<triax.ThermalCalibration {} order={} T={:.1f}..{:.1f} deg C>", to_string(t.sensor),
                           t.order, t.T_min, t.T_max);
      });

  result_class<StaticInterval>(m, "StaticInterval", "A still interval [begin, end) of sample indices.")
      .def_readonly("begin", &StaticInterval::begin)
      .def_readonly("end", &StaticInterval::end)
      .def_property_readonly("samples", &StaticInterval::size)
      .def_property_readonly(
          "mean", [](const StaticInterval& iv) { return iv.mean[Sensor::accelerometer]; },
          "the accelerometer's mean reading over it")
      .def("__repr__",
           [](const StaticInterval& iv) { return fmt::format("<triax.StaticInterval [{}, {})>", iv.begin, iv.end); });

  result_class<ImuCalibration>(m, "ImuCalibration", "All sensors from one multi-pose recording.")
      .def_readonly("accel", &ImuCalibration::accelerometer)
      .def_readonly("gyro", &ImuCalibration::gyroscope)
      .def_readonly("mag", &ImuCalibration::magnetometer, "a Calibration, or None without a magnetometer")
      .def_readonly("threshold_factor", &ImuCalibration::threshold_factor,
                    "the still detector's threshold the sweep chose, x the noise variance")
      .def_property_readonly("poses", [](const ImuCalibration& c) { return c.poses.size(); })
      .def_property_readonly(
          "dip_deg",
          [](const ImuCalibration& c) -> std::optional<double> {
            if (!c.alignment) return std::nullopt;
            return c.alignment->dip_deg;
          },
          "the field's dip below the horizontal, or None without a magnetometer")
      .def_readonly("warnings", &ImuCalibration::warnings)
      .def("__repr__", [](const ImuCalibration& c) {
        return fmt::format("<triax.ImuCalibration poses={} mag={}>", c.poses.size(), c.magnetometer ? "yes" : "no");
      });

  result_class<ThermalFit>(m, "ThermalFit", "Bias against temperature of each sensor asked for.")
      .def_property_readonly("accel", [](const ThermalFit& f) { return thermal_of(f, Sensor::accelerometer); })
      .def_property_readonly("gyro", [](const ThermalFit& f) { return thermal_of(f, Sensor::gyroscope); })
      .def_property_readonly("mag", [](const ThermalFit& f) { return thermal_of(f, Sensor::magnetometer); })
      .def_readonly("still_samples", &ThermalFit::still_samples)
      .def_readonly("moving_samples", &ThermalFit::moving_samples);
}

}  // namespace triax::python
