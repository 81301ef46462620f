// Allan deviation speed: one axis, about 90 log-spaced averaging factors.
#include <benchmark/benchmark.h>

#include <vector>

#include "triax/noise/allan.hpp"
#include "triax/sim/random.hpp"

namespace triax::bench {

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

}  // namespace triax::bench
