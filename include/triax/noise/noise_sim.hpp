// Seeded rate-sensor noise with chosen IEEE 952 coefficients (noise/noise_model.hpp),
// three independent axes:
//  - white rate noise: N sqrt(rate) per sample;
//  - bias instability: flicker noise by Kasdin & Walter's power-law filter
//    (h_0 = 1, h_k = h_{k-1} (k - 1/2) / k) applied by FFT to white noise of variance
//    B^2: one-sided spectrum B^2 / (pi f), whose Allan deviation is the 0.664 B plateau
//    (checked by a test; small m read a little higher, as discrete flicker does);
//  - rate random walk: a bias stepping by K sqrt(dt) per sample;
//  - quantisation: white angle noise of standard deviation Q, differenced;
//  - rate ramp: R t.
// Then, optionally, the sensor's own digital filter on the output, as MEMS parts have one:
//  - a moving average over `filter_value` output samples (a decimation filter longer than
//    the output interval: neighbours share samples);
//  - a first-order low-pass of bandwidth `filter_value` Hz, y_k = y_{k-1} + a (x_k - y_{k-1}),
//    a = 1 - exp(-2 pi f / rate).
// Both have unit gain at zero frequency, so every coefficient keeps its meaning at long tau
// and the simulated N is the truth a fit must find beyond the filter's bend.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "triax/core/expected.hpp"
#include "triax/noise/noise_model.hpp"

namespace triax {

enum class SensorFilter { none, moving_average, low_pass };

struct NoiseSimOptions {
  std::uint64_t seed = 1;
  double rate_hz = 100.0;
  std::size_t samples = 360000;
  NoiseCoefficients coefficients;
  SensorFilter filter = SensorFilter::none;
  double filter_value = 0.0;  // moving average: output samples (an integer >= 1); low-pass: Hz

  Status validate() const;
};

Expected<Eigen::Matrix3Xd> simulate_noise(const NoiseSimOptions& options);

}  // namespace triax
