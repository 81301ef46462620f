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

namespace {

// What allan() returns: the curve and, per axis, its noise terms.
struct AllanResult {
  AllanCurve curve;
  std::vector<NoiseFit> fits;
};

}  // namespace

void bind_noise(py::module_& m) {
  result_class<NoiseParameter>(m, "NoiseParameter", "One IEEE 952 noise term of one axis.")
      .def_readonly("present", &NoiseParameter::present, "False: the curve shows no region of it")
      .def_readonly("value", &NoiseParameter::value, "the coefficient, e.g. N in unit / sqrt(Hz)")
      .def_property_readonly("ci95", [](const NoiseParameter& p) { return py::make_tuple(p.lower, p.upper); })
      .def_property_readonly("region_s", [](const NoiseParameter& p) { return py::make_tuple(p.tau_from, p.tau_to); });

  result_class<ConventionalNoise>(m, "ConventionalNoise", "The figures read off the curve as datasheets do.")
      .def_readonly("white_noise", &ConventionalNoise::white_noise)
      .def_readonly("bias_instability", &ConventionalNoise::bias_instability)
      .def_readonly("bias_instability_tau_s", &ConventionalNoise::bias_instability_tau_s)
      .def_readonly("rate_random_walk", &ConventionalNoise::rate_random_walk);

  result_class<GoodnessOfFit>(m, "GoodnessOfFit", "The noise model against the curve.")
      .def_readonly("chi_square", &GoodnessOfFit::chi_square)
      .def_readonly("dof", &GoodnessOfFit::dof)
      .def_readonly("p_value", &GoodnessOfFit::p_value)
      .def_property_readonly(
          "unexplained",
          [](const GoodnessOfFit& g) {
            py::list out;
            for (const UnexplainedRange& r : g.unexplained) out.append(py::make_tuple(r.tau_from, r.tau_to));
            return out;
          },
          "(tau_from, tau_to) ranges the model does not explain");

  auto fit = result_class<NoiseFit>(m, "NoiseFit", "One axis's noise terms, with the conventional figures.");
  fit.def_readonly("conventional", &NoiseFit::conventional)
      .def_readonly("filtered_to_s", &NoiseFit::filtered_to_s)
      .def_property_readonly("fit_region_s", [](const NoiseFit& f) { return py::make_tuple(f.fit_from_s, f.fit_to_s); })
      .def_readonly("goodness_of_fit", &NoiseFit::goodness);
  for (std::size_t k = 0; k < std::size(kNoiseTerms); ++k) {
    fit.def_property_readonly(
        std::string(to_string(kNoiseTerms[k])).c_str(),
        [k](const NoiseFit& f) -> const NoiseParameter& { return f.parameters.at(k); },
        py::return_value_policy::reference_internal);
  }

  result_class<AllanResult>(m, "AllanDeviation", "The overlapping Allan deviation of each axis, with its noise terms.")
      .def_property_readonly(
          "tau", [](const AllanResult& r) { return r.curve.tau; }, "seconds")
      .def_property_readonly(
          "m", [](const AllanResult& r) { return r.curve.m; }, "averaging factors")
      .def_property_readonly("pairs", [](const AllanResult& r) { return r.curve.pairs; })
      .def_property_readonly(
          "adev",
          [](const AllanResult& r) {
            py::list adev;
            for (const auto& axis : r.curve.adev) adev.append(py::array_t<double>(py::cast(axis)));
            return adev;
          },
          "per axis, in the input's unit")
      .def_readonly("parameters", &AllanResult::fits, "per axis, a NoiseFit");

  m.def(
      "allan",
      [](const py::handle& x, double rate, int per_decade, std::size_t max_factor) {
        const SampleArray a(x, "x");
        const io::Recording rec = recording_of({{Sensor::gyroscope, &a}}, rate);
        AllanOptions o;
        o.per_decade = per_decade;
        o.max_factor = max_factor;
        AllanResult out{unwrap(without_gil([&] { return allan_of_recording(rec, Sensor::gyroscope, o); })), {}};
        for (const auto& axis : out.curve.adev) {
          out.fits.push_back(fit_noise(out.curve.tau, axis, out.curve.m, out.curve.samples));
        }
        return out;
      },
      py::arg("x"), py::arg("rate"), py::arg("per_decade") = 10, py::arg("max_factor") = 0,
      "Overlapping Allan deviation of each column, with the IEEE 952 noise terms (an AllanDeviation).");
}

}  // namespace triax::python
