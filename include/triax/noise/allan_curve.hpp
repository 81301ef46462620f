// Allan deviation curves of a sensor's three axes, from a recording in memory or
// streamed from a text or .npy file.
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
  // A .npy file: the phase history held for all axes together; factors whose 2 m it cannot
  // hold re-read the file instead (allan_long_factors.hpp), so memory stays flat in N.
  std::size_t history_bytes = std::size_t{384} << 20;

  // 1..1000 factors per decade, threads >= 0, some history (at least a megabyte).
  Status validate() const;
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

// The samples in [start_s, end_s) seconds from the first (end_s <= 0: to the end).
struct TimeWindow {
  double start_s = 0.0;
  double end_s = 0.0;
  bool all() const { return start_s <= 0 && end_s <= 0; }
};

// A text or .npy file, streamed, equal to the last bit to allan_of_recording of the loaded
// file. The rate is the median step of the time column (load.rate_hz without one). A .npy
// without a window: one pass for the factors whose history fits options.history_bytes, then
// the longer ones from cursors re-reading the file: memory flat in N, to the last bit of the
// phase values (the sums to rounding). Else one pass, keeping the phase values the factors
// still need: bounded by options.max_factor, about 24 bytes a sample without it (a recording
// loaded whole takes 40). Samples beyond 1e100 take a second pass, scaled.
Expected<AllanCurve> allan_of_file(const std::string& path, Sensor sensor, const io::LoadOptions& load,
                                   const AllanOptions& options, TimeWindow window = {});

}  // namespace triax
