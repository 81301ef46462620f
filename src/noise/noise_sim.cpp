#include "triax/noise/noise_sim.hpp"

#include <fmt/format.h>

#include <cmath>
#include <complex>
#include <unsupported/Eigen/FFT>
#include <vector>

#include "triax/sim/random.hpp"

namespace triax {
namespace {

// Flicker noise of n samples from white noise of unit variance: the Kasdin & Walter
// filter for alpha = 1, applied as a linear (not circular) convolution by FFT.
std::vector<double> flicker(sim::Random& rng, std::size_t n) {
  std::size_t size = 1;
  while (size < 2 * n) size *= 2;
  std::vector<double> h(size, 0.0), w(size, 0.0);
  h[0] = 1.0;
  for (std::size_t k = 1; k < n; ++k) h[k] = h[k - 1] * (static_cast<double>(k) - 0.5) / static_cast<double>(k);
  for (std::size_t k = 0; k < n; ++k) w[k] = rng.normal();
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> H, W;
  fft.fwd(H, h);
  fft.fwd(W, w);
  for (std::size_t k = 0; k < H.size(); ++k) W[k] *= H[k];
  std::vector<double> out;
  fft.inv(out, W);
  out.resize(n);
  return out;
}

// The sensor's own filter, in place.
template <class Row>
void filter_axis(const NoiseSimOptions& o, Row&& y) {
  const Eigen::Index n = y.size();
  if (o.filter == SensorFilter::moving_average) {
    const auto L = static_cast<Eigen::Index>(o.filter_value);
    const Eigen::VectorXd x = y.transpose();
    double sum = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      sum += x[i];
      if (i >= L) sum -= x[i - L];
      // The first L - 1 outputs average what there is so far.
      y[i] = sum / static_cast<double>(std::min<Eigen::Index>(i + 1, L));
    }
  } else if (o.filter == SensorFilter::low_pass) {
    const double a = 1.0 - std::exp(-2 * M_PI * o.filter_value / o.rate_hz);
    double state = y[0];
    for (Eigen::Index i = 0; i < n; ++i) {
      state += a * (y[i] - state);
      y[i] = state;
    }
  }
}

}  // namespace

Status NoiseSimOptions::validate() const {
  const NoiseSimOptions& o = *this;
  if (!(o.rate_hz > 0)) return Error{fmt::format("rate {} Hz: expected > 0", o.rate_hz)};
  if (o.samples < 2 || o.samples > 500'000'000) return Error{"samples: expected 2..5e8"};
  for (double c : o.coefficients.value) {
    if (!(c >= 0) || !std::isfinite(c)) return Error{"noise coefficients must be finite and >= 0"};
  }
  if (o.filter == SensorFilter::moving_average &&
      !(o.filter_value >= 1 && o.filter_value == std::floor(o.filter_value) && o.filter_value <= 1e6)) {
    return Error{fmt::format("moving-average filter of {} samples: expected a whole number 1..1e6", o.filter_value)};
  }
  if (o.filter == SensorFilter::low_pass && !(o.filter_value > 0 && o.filter_value < o.rate_hz / 2)) {
    return Error{
        fmt::format("low-pass filter of {} Hz: expected 0 < f < rate / 2 = {} Hz", o.filter_value, o.rate_hz / 2)};
  }
  return Ok{};
}

Expected<Eigen::Matrix3Xd> simulate_noise(const NoiseSimOptions& o) {
  if (auto valid = o.validate(); !valid) return valid.error();
  const NoiseCoefficients& c = o.coefficients;
  const double dt = 1.0 / o.rate_hz;
  const auto n = static_cast<Eigen::Index>(o.samples);
  Eigen::Matrix3Xd y = Eigen::Matrix3Xd::Zero(3, n);
  sim::Random rng(o.seed);
  for (int axis = 0; axis < 3; ++axis) {
    const double white = c[NoiseTerm::random_walk] * std::sqrt(o.rate_hz);
    const double walk = c[NoiseTerm::rate_random_walk] * std::sqrt(dt);
    double bias = 0.0, previous_angle_error = c[NoiseTerm::quantization] * rng.normal();
    for (Eigen::Index i = 0; i < n; ++i) {
      double v = white * rng.normal();
      bias += walk * rng.normal();
      const double angle_error = c[NoiseTerm::quantization] * rng.normal();
      v += bias + (angle_error - previous_angle_error) / dt + c[NoiseTerm::rate_ramp] * static_cast<double>(i) * dt;
      previous_angle_error = angle_error;
      y(axis, i) = v;
    }
    if (c[NoiseTerm::bias_instability] > 0) {
      const double scale = c[NoiseTerm::bias_instability];
      const std::vector<double> f = flicker(rng, o.samples);
      for (Eigen::Index i = 0; i < n; ++i) y(axis, i) += scale * f[static_cast<std::size_t>(i)];
    }
    filter_axis(o, y.row(axis));
  }
  return y;
}

}  // namespace triax
