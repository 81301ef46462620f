#include "triax/noise/allan_curve.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <thread>

#include "allan_long_factors.hpp"
#include "triax/io/median_step.hpp"
#include "triax/io/sensor_stream.hpp"
#include "triax/noise/allan.hpp"

namespace triax {
Status AllanOptions::validate() const {
  if (per_decade < 1 || per_decade > 1000) {
    return Error{fmt::format("{} averaging factors per decade: expected 1..1000", per_decade)};
  }
  if (threads < 0) return Error{fmt::format("{} threads: expected >= 0 (0: every core)", threads)};
  return Ok{};
}

namespace {

// --taus all: every factor costs a pass over the samples; beyond this many sums, hours of work.
constexpr double kMostSums = 2e10;

// The largest averaging factor for this many samples (two pairs at least), or the cap.
std::size_t largest_factor(std::size_t samples, const AllanOptions& options) {
  const std::size_t top = samples > 0 ? (samples - 1) / 2 : 0;
  return options.max_factor > 0 ? std::min(top, options.max_factor) : top;
}

// --taus all costs a pass over the samples per factor.
bool too_many_sums(std::size_t samples, const AllanOptions& options) {
  return options.spacing == TauSpacing::all &&
         static_cast<double>(largest_factor(samples, options)) * static_cast<double>(samples) > kMostSums;
}

Status check_inputs(std::size_t samples, double rate_hz, const AllanOptions& options) {
  if (auto valid = options.validate(); !valid) return valid;
  if (!(rate_hz > 0)) {
    return (Message{} << "the Allan deviation needs the sample rate: a time column or "
                      << ask_for("LoadOptions::rate_hz", "HZ"))
        .error(ErrorCode::bad_input);
  }
  if (samples < 5) return Error{fmt::format("only {} samples; the Allan deviation needs at least 5", samples)};
  if (too_many_sums(samples, options)) {
    const std::size_t top = largest_factor(samples, options);
    return (Message{} << fmt::format("every averaging factor up to {} over {} samples is {:.1e} sums, hours of "
                                     "work: cap the factors (",
                                     top, samples, static_cast<double>(top) * static_cast<double>(samples))
                      << mention("AllanOptions::max_factor")
                      << ") or space them (octave, decade, or a count per decade)")
        .error(ErrorCode::invalid_option);
  }
  return Ok{};
}

// Never a non-finite deviation in the output: the sums overflowed on samples near the largest
// double (the streamed path cannot scale them first).
Status check_finite(const AllanCurve& c, const std::string& path) {
  for (std::size_t k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < c.adev[k].size(); ++i) {
      if (!std::isfinite(c.adev[k][i])) {
        return Error{
            fmt::format("{}: the Allan sums of axis {} overflow at tau {:g} s: samples near the largest "
                        "double (a spike of 1e300?); remove them or scale the data",
                        path, "xyz"[k], c.tau[i])};
      }
    }
  }
  return Ok{};
}

void set_rate(AllanCurve& c, double rate_hz) {
  c.rate_hz = rate_hz;
  c.tau.clear();
  for (std::size_t m : c.m) c.tau.push_back(static_cast<double>(m) / rate_hz);
}

AllanCurve start_curve(Sensor sensor, double rate_hz, std::size_t samples, const std::vector<std::size_t>& factors) {
  AllanCurve c;
  c.sensor = sensor;
  c.samples = samples;
  c.m = factors;
  set_rate(c, rate_hz);
  return c;
}

// Samples beyond this would overflow the sums of squares: they are scaled by a power of two
// (exact) and the deviation scaled back.
constexpr double kLargestUnscaled = 1e100;

double power_of_two_above(double largest) {
  return largest > kLargestUnscaled ? std::exp2(std::ceil(std::log2(largest))) : 1.0;
}

// The factors whose history (2 m and the blocks about it, for three axes) fits the budget.
std::size_t held_factors(const std::vector<std::size_t>& factors, const AllanOptions& options) {
  const std::size_t per_axis = options.history_bytes / (3 * sizeof(double));
  std::size_t count = 0;
  while (count < factors.size() && 2 * factors[count] + 3 * OverlappingAllan::kCheckpointEvery <= per_axis) ++count;
  return count;
}

// A whole .npy array: one pass for the time column and the factors whose history is held,
// then the longer factors from cursors over the file.
Expected<AllanCurve> allan_of_npy(const io::NpyHeader& header, Sensor sensor, const io::ColumnMap& map,
                                  const io::LoadOptions& load, const AllanOptions& options) {
  if (auto s = check_inputs(header.rows, load.rate_hz > 0 || map.time ? 1.0 : 0.0, options); !s) return s.error();
  const std::array<int, 3> columns = *map[sensor];
  io::MedianStep steps;
  io::NpyTimeCheck time_check(header.path, io::time_limit(load.time_unit));
  const double to_ns = io::nanoseconds_per(load.time_unit);
  const auto factors = averaging_factors(header.rows, options.spacing, options.per_decade, options.max_factor);
  const std::size_t held = held_factors(factors, options);
  const std::vector<std::size_t> short_factors(factors.begin(), factors.begin() + static_cast<std::ptrdiff_t>(held));
  const std::vector<std::size_t> long_factors(factors.begin() + static_cast<std::ptrdiff_t>(held), factors.end());
  AllanCurve curve = start_curve(sensor, 0.0, header.rows, factors);
  std::array<OverlappingAllan, 3> engines{OverlappingAllan(short_factors, options.threads),
                                          OverlappingAllan(short_factors, options.threads),
                                          OverlappingAllan(short_factors, options.threads)};
  std::vector<int> cols(columns.begin(), columns.end());
  if (map.time) cols.push_back(*map.time);
  // Progress in rows: the pass, then the long factors' pairs.
  const std::size_t long_pairs = long_factors.empty() ? 0 : header.rows + 1 - 2 * long_factors.front();
  const std::uint64_t total_rows = header.rows + long_pairs;
  const std::uint64_t row_bytes = header.cols * static_cast<std::uint64_t>(header.item_size);
  Status time_status = Ok{};
  auto status = io::read_npy_columns(
      header, cols,
      [&](const std::vector<std::vector<double>>& block, std::size_t rows, std::size_t first_row) {
        if (!time_status) return;
        if (map.time) {
          time_status = time_check.check(block[3], rows, first_row);
          if (!time_status) return;
          for (std::size_t i = 0; i < rows; ++i) steps.add(std::llround(block[3][i] * to_ns));
        }
        for (std::size_t k = 0; k < 3; ++k) engines[k].add(block[k].data(), rows);
      },
      [&](std::uint64_t done, std::uint64_t) {
        if (load.progress) load.progress(done / row_bytes, total_rows);
      });
  if (!status) return status.error();
  if (!time_status) return time_status.error();
  for (std::size_t k = 0; k < 3; ++k) {
    auto r = engines[k].result();
    curve.adev[k] = std::move(r.deviation);
    curve.pairs = std::move(r.pairs);
  }
  if (!long_factors.empty()) {
    std::vector<ChannelPhase> channels;
    for (const auto& e : engines) channels.push_back({e.offset(), e.checkpoints()});
    const std::vector<int> axes(columns.begin(), columns.end());
    auto open_rows = [&]() -> Expected<SampleRows> {
      auto reader = io::NpyColumnReader::open(header, axes);
      if (!reader) return reader.error();
      auto shared = std::make_shared<io::NpyColumnReader>(std::move(*reader));
      return SampleRows([shared](std::size_t first, std::size_t rows, std::vector<std::vector<double>>& out) {
        return shared->read(first, rows, out);
      });
    };
    LongFactorOptions long_options;
    long_options.every = OverlappingAllan::kCheckpointEvery;
    long_options.threads = options.threads > 0 ? options.threads : (std::thread::hardware_concurrency() > 1 ? 2 : 1);
    if (load.progress) {
      long_options.progress = [&](std::size_t done, std::size_t) { load.progress(header.rows + done, total_rows); };
    }
    auto sums = long_factor_sums(long_factors, header.rows, channels, open_rows, long_options);
    if (!sums) return sums.error();
    for (std::size_t j = 0; j < long_factors.size(); ++j) {
      const std::size_t pairs = header.rows + 1 - 2 * long_factors[j];
      for (std::size_t k = 0; k < 3; ++k)
        curve.adev[k].push_back(OverlappingAllan::deviation((*sums)[j][k], pairs, long_factors[j]));
      curve.pairs.push_back(pairs);
    }
  }
  if (map.time) {
    auto rate = io::rate_from_steps(steps, header.path);
    if (!rate) return rate.error();
    set_rate(curve, *rate);
  } else {
    set_rate(curve, load.rate_hz);
  }
  if (auto s = check_finite(curve, header.path); !s) return s.error();
  return curve;
}

// What one streamed pass over a file gives.
struct StreamedPass {
  std::array<OverlappingAllan::Result, 3> results;
  std::size_t samples = 0;  // in the window
  std::array<double, 3> largest{};
  double rate_hz = 0.0;
  bool abandoned = false;  // --taus all grew past what check_inputs allows
};

// Every sample of the window through three open-ended engines, each axis divided by its scale.
Expected<StreamedPass> stream_pass(const std::string& path, Sensor sensor, const io::LoadOptions& load,
                                   const AllanOptions& options, TimeWindow window, const std::array<double, 3>& scale) {
  const FactorRule rule{options.spacing, options.per_decade, options.max_factor};
  std::array<OverlappingAllan, 3> engines{OverlappingAllan(rule, options.threads),
                                          OverlappingAllan(rule, options.threads),
                                          OverlappingAllan(rule, options.threads)};
  StreamedPass pass;
  io::MedianStep steps;
  std::size_t row = 0;
  std::int64_t t0 = 0;
  std::vector<double> axis;
  auto s = io::stream_sensor(path, sensor, load, [&](const io::SampleBlock& b) {
    const auto rows = static_cast<std::size_t>(b.x.cols());
    if (!b.t_ns.empty()) {
      if (row == 0) t0 = b.t_ns[0];
      for (std::int64_t t : b.t_ns) steps.add(t);
    }
    // The rows of this block inside the window, as Recording::time_s counts time.
    std::size_t from = 0, to = rows;
    if (!window.all()) {
      const auto time_s = [&](std::size_t i) {
        if (!b.t_ns.empty()) return static_cast<double>(b.t_ns[i] - t0) * 1e-9;
        const auto index = static_cast<double>(row + i);
        return load.rate_hz > 0 ? index / load.rate_hz : index;
      };
      while (from < rows && time_s(from) < window.start_s) ++from;
      if (window.end_s > 0) {
        to = from;
        while (to < rows && time_s(to) < window.end_s) ++to;
      }
    }
    row += rows;
    if (to <= from) return;
    const std::size_t count = to - from;
    pass.samples += count;
    if (pass.abandoned) return;
    axis.resize(count);
    for (std::size_t k = 0; k < 3; ++k) {
      for (std::size_t i = 0; i < count; ++i) {
        const double v = b.x(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(from + i));
        pass.largest[k] = std::max(pass.largest[k], std::abs(v));
        axis[i] = v / scale[k];
      }
      engines[k].add(axis.data(), count);
    }
    // Every factor costs a pass: stop the work where check_inputs will refuse it anyway.
    pass.abandoned = too_many_sums(pass.samples, options);
  });
  if (!s) return s.error();
  if (!load.read_time || steps.steps() == 0) {
    pass.rate_hz = load.rate_hz;
  } else {
    auto rate = io::rate_from_steps(steps, path);
    if (!rate) return rate.error();
    pass.rate_hz = *rate;
  }
  if (!pass.abandoned) {
    for (std::size_t k = 0; k < 3; ++k) pass.results[k] = engines[k].result();
  }
  return pass;
}

}  // namespace

Expected<AllanCurve> allan_of_recording(const io::Recording& rec, Sensor sensor, const AllanOptions& options) {
  if (!rec.has(sensor)) return Error{fmt::format("{}: the file has no {} columns", rec.path, to_string(sensor))};
  const Eigen::Matrix3Xd& x = rec[sensor];
  const auto n = static_cast<std::size_t>(x.cols());
  if (auto s = check_inputs(n, rec.rate_hz, options); !s) return s.error();
  const auto factors = averaging_factors(n, options.spacing, options.per_decade, options.max_factor);
  AllanCurve curve = start_curve(sensor, rec.rate_hz, n, factors);
  std::vector<double> axis(n);
  for (int k = 0; k < 3; ++k) {
    const double scale = power_of_two_above(x.row(k).cwiseAbs().maxCoeff());
    for (std::size_t i = 0; i < n; ++i) axis[i] = x(k, static_cast<Eigen::Index>(i)) / scale;
    OverlappingAllan allan(factors, options.threads);
    allan.add(axis.data(), n);
    auto r = allan.result();
    for (double& d : r.deviation) d *= scale;
    curve.adev[static_cast<std::size_t>(k)] = std::move(r.deviation);
    curve.pairs = std::move(r.pairs);
  }
  if (auto s = check_finite(curve, rec.path); !s) return s.error();
  return curve;
}

Expected<AllanCurve> allan_of_file(const std::string& path, Sensor sensor, const io::LoadOptions& load,
                                   const AllanOptions& options, TimeWindow window) {
  if (io::is_npy_path(path) && window.all()) {
    auto header = io::inspect_npy(path);
    if (!header) return header.error();
    auto map = io::npy_columns(*header, load.columns, sensor);
    if (!map) return map.error();
    if (!load.read_time) map->time.reset();
    return allan_of_npy(*header, sensor, *map, load, options);
  }
  std::array<double, 3> scale{1.0, 1.0, 1.0};
  auto pass = stream_pass(path, sensor, load, options, window, scale);
  if (!pass) return pass.error();
  if (pass->samples == 0) {
    return Error{fmt::format("{}: no samples between {} s and {} s", path, window.start_s, window.end_s)};
  }
  if (auto s = check_inputs(pass->samples, pass->rate_hz, options); !s) return s.error();
  // The loaded path scales samples beyond 1e100 before summing; so does a second pass.
  bool rescale = false;
  for (std::size_t k = 0; k < 3; ++k) {
    scale[k] = power_of_two_above(pass->largest[k]);
    rescale = rescale || scale[k] != 1.0;
  }
  if (rescale) {
    pass = stream_pass(path, sensor, load, options, window, scale);
    if (!pass) return pass.error();
  }
  AllanCurve curve = start_curve(sensor, pass->rate_hz, pass->samples, pass->results[0].factors);
  for (std::size_t k = 0; k < 3; ++k) {
    for (double& d : pass->results[k].deviation) d *= scale[k];
    curve.adev[k] = std::move(pass->results[k].deviation);
  }
  curve.pairs = std::move(pass->results[0].pairs);
  if (auto s = check_finite(curve, path); !s) return s.error();
  return curve;
}

}  // namespace triax
