// Noise: the overlapping Allan deviation with its noise terms.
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

void bind_noise(py::module_& m) {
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
}

}  // namespace triax::python
