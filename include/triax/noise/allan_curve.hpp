// Allan deviation curves of a sensor's three axes, from a recording in memory or
// streamed from a .npy file.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "triax/core/expected.hpp"
#include "triax/core/sensor.hpp"
#include "triax/io/npy.hpp"
#include "triax/io/recording.hpp"
#include "triax/noise/allan.hpp"

namespace triax {

struct AllanOptions {
  TauSpacing spacing = TauSpacing::per_decade;
  int per_decade = 10;
  std::size_t max_factor = 0;  // 0: up to (N - 1) / 2
  int threads = 0;
};

struct AllanCurve {
  Sensor sensor = Sensor::gyroscope;
  double rate_hz = 0.0;
  std::size_t samples = 0;
  std::vector<std::size_t> m;
  std::vector<double> tau;                  // m / rate, seconds
  std::array<std::vector<double>, 3> adev;  // per axis, in the input's unit
  std::vector<std::size_t> pairs;
};

Expected<AllanCurve> allan_of_recording(const io::Recording& rec, Sensor sensor, const AllanOptions& options);

// Columns: the sensor's x, y, z (0-based). Memory: one ring of 2 m_max phase values per
// axis in flight; axes are done in as many passes as keep that under 1 GiB.
Expected<AllanCurve> allan_of_npy(const io::NpyHeader& header, Sensor sensor, const std::array<int, 3>& columns,
                                  double rate_hz, const AllanOptions& options,
                                  const io::ProgressCallback& progress = {});

}  // namespace triax
