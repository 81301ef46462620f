// Fitting speed on data already in memory.
#include <benchmark/benchmark.h>

#include "bench_data.hpp"
#include "triax/fit/ellipsoid_li.hpp"
#include "triax/fit/merayo.hpp"

namespace triax::bench {

// The streaming accumulation plus the solve: what `li` costs after reading.
static void BM_LiFit(benchmark::State& state) {
  const Eigen::Matrix3Xd& x = tumble_mag(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    QuadricScatter scatter;
    scatter.add(x);
    auto e = fit_li_ellipsoid(scatter, true);
    benchmark::DoNotOptimize(e);
  }
  state.SetItemsProcessed(state.iterations() * x.cols());
}
BENCHMARK(BM_LiFit)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

// The full calibration result, including the residual figures over every sample.
static void BM_LiCalibration(benchmark::State& state) {
  const Eigen::Matrix3Xd& x = tumble_mag(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto cal = fit_li(Sensor::magnetometer, x, {});
    benchmark::DoNotOptimize(cal);
  }
}
BENCHMARK(BM_LiCalibration)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_Merayo(benchmark::State& state) {
  const Eigen::Matrix3Xd& x = tumble_mag(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    auto cal = fit_merayo(Sensor::magnetometer, x, {});
    benchmark::DoNotOptimize(cal);
  }
}
BENCHMARK(BM_Merayo)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace triax::bench
