// Allan deviation speed: the engine on one axis, and a three-axis .npy file at the factors
// allantools' peer uses (../shared/peers/peers.py taus), whole history held or not.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "triax/io/npy.hpp"
#include "triax/noise/allan.hpp"
#include "triax/noise/allan_curve.hpp"
#include "triax/sim/random.hpp"

namespace triax::bench {
namespace {

// A still gyroscope, float64, three columns, written once to the temp directory.
const std::string& still_npy(std::size_t rows) {
  static std::map<std::size_t, std::string> paths;
  auto it = paths.find(rows);
  if (it != paths.end()) return it->second;
  const std::string path =
      (std::filesystem::temp_directory_path() / ("triax-bench-still-" + std::to_string(rows) + ".npy")).string();
  sim::Random rng(1);
  (void)io::write_npy(path, rows, 3, [&](std::size_t, double* o) {
    for (int k = 0; k < 3; ++k) o[k] = 1e-3 * rng.normal();
  });
  return paths[rows] = path;
}

}  // namespace

static void BM_OverlappingAllan(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::vector<double> y(n);
  sim::Random rng(1);
  for (auto& v : y) v = rng.normal();
  const auto factors = averaging_factors(n, 13);
  for (auto _ : state) {
    OverlappingAllan allan(factors, static_cast<int>(state.range(1)));
    allan.add(y.data(), n);
    benchmark::DoNotOptimize(allan.result());
  }
  state.counters["factors"] = static_cast<double>(factors.size());
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(n));
}
BENCHMARK(BM_OverlappingAllan)->Args({10000000, 1})->Args({10000000, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

// allan_of_file on N x 3 float64 at 17 factors a decade up to N / 10 (94 at 10^7, from 1 to
// 10^6 as the peer's 92), history held (range 1 = 0) or 64 MiB of it (= 1: the longer
// factors from cursors re-reading the file).
static void BM_AllanOfNpy(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const std::string& path = still_npy(n);
  io::LoadOptions load;
  load.rate_hz = 100;
  load.read_time = false;
  AllanOptions options;
  options.per_decade = 17;
  options.max_factor = n / 10;
  if (state.range(1) == 1) options.history_bytes = std::size_t{64} << 20;
  std::size_t factors = 0;
  for (auto _ : state) {
    auto curve = allan_of_file(path, Sensor::gyroscope, load, options);
    if (!curve) state.SkipWithError(curve.error().message.c_str());
    factors = curve ? curve->m.size() : 0;
    benchmark::DoNotOptimize(curve);
  }
  state.counters["factors"] = static_cast<double>(factors);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(3 * n));
}
BENCHMARK(BM_AllanOfNpy)->Args({10000000, 0})->Args({10000000, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace triax::bench
