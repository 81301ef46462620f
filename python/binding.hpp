// What every part of the Python bindings shares: library Errors as ValueError, (N, 3) arrays
// seen as samples, recordings assembled from arrays, and work run without the GIL.
#pragma once

#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>

#include "triax/fit/calibrate.hpp"
#include "triax/io/recording.hpp"
#include "triax/static/static_detector.hpp"

namespace py = pybind11;

namespace triax::python {

// An error's message with the options it mentions said as this module's keywords
// (error_words.cpp).
std::string python_words(const Error& error);

template <class T>
T unwrap(Expected<T> e) {
  if (!e) throw py::value_error(python_words(e.error()));
  return std::move(*e);
}

// A result class, read by attribute (r.poses) and, as when results were dicts, by key
// (r["poses"]): code written against those keeps working.
template <class T>
py::class_<T> result_class(py::module_& m, const char* name, const char* doc) {
  py::class_<T> c(m, name, doc);
  c.def(
      "__getitem__",
      [](const py::object& self, const std::string& key) -> py::object {
        if (key.empty() || key[0] == '_' || !py::hasattr(self, key.c_str())) throw py::key_error(key);
        return self.attr(key.c_str());
      },
      py::arg("key"));
  return c;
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

inline py::array_t<double> to_array(const Eigen::Matrix3Xd& x) {
  py::array_t<double> out({static_cast<py::ssize_t>(x.cols()), py::ssize_t{3}});
  std::copy(x.data(), x.data() + x.size(), out.mutable_data());
  return out;
}

inline io::Recording recording_of(std::initializer_list<std::pair<Sensor, const SampleArray*>> sensors, double rate) {
  io::Recording rec;
  rec.path = "array";
  rec.rate_hz = rate;
  std::size_t n = 0;
  for (const auto& [sensor, array] : sensors) {
    if (!array) continue;
    if (n && array->rows() != n) throw py::value_error("the arrays must have the same number of rows");
    n = array->rows();
    rec.sensors[sensor] = Eigen::Matrix3Xd(array->view());
  }
  return rec;
}

inline Method method_of(const std::string& name) {
  const auto m = method_from_string(name);
  if (!m)
    throw py::value_error(
        fmt::format("method {}: expected auto, bias, six-position, norm, li, merayo, frosio or ml", name));
  return *m;
}

inline StaticOptions still_of(double min_static, double window, double threshold) {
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

inline Calibration run_calibration(const io::Recording& rec, Sensor sensor, const CalibrateOptions& co) {
  return unwrap(without_gil([&] { return calibrate(rec, sensor, co); })).calibration;
}

inline std::optional<py::array_t<double>> optional_matrix(const std::optional<Eigen::Matrix3d>& m) {
  if (!m) return std::nullopt;
  return py::array_t<double>(py::cast(*m));
}

// The module's parts, by topic.
void bind_results(py::module_& m);      // Calibration, ThermalCalibration
void bind_reading(py::module_& m);      // Recording, read, inspect
void bind_calibration(py::module_& m);  // static_intervals, calibrate_*
void bind_noise(py::module_& m);        // allan
void bind_commands(py::module_& m);     // run_command, report_assets

}  // namespace triax::python
