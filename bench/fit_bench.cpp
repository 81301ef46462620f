// Fitting speed on data already in memory.
#include <benchmark/benchmark.h>

#include "bench_data.hpp"
#include "triax/fit/ellipsoid_li.hpp"
#include "triax/fit/imu_calibration.hpp"
#include "triax/fit/mag_calibrator.hpp"
#include "triax/fit/merayo.hpp"
#include "triax/quality/gravity_field_angle.hpp"
#include "triax/quality/still_sample_stream.hpp"
#include "triax/sim/simulator.hpp"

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

// The trusted magnetometer calibration over 10^7 samples fed in 65536-sample blocks (a
// 10^6-sample tumble ten times over), then finished: model choice, screening, ML fit,
// coverage, heading error. Memory: the kept samples, reported as a counter.
static void BM_MagCalibratorStream(benchmark::State& state) {
  const Eigen::Matrix3Xd& x = tumble_mag(1000000);
  const auto total = static_cast<Eigen::Index>(state.range(0));
  constexpr Eigen::Index kBlock = 65536;
  std::size_t kept = 0;
  for (auto _ : state) {
    MagCalibrator calibrator;
    for (Eigen::Index done = 0; done < total;) {
      const Eigen::Index start = done % x.cols(), n = std::min({kBlock, x.cols() - start, total - done});
      calibrator.add(x.middleCols(start, n));
      done += n;
    }
    kept = calibrator.kept();
    auto cal = calibrator.finish();
    if (!cal) state.SkipWithError(cal.error().message.c_str());
    benchmark::DoNotOptimize(cal);
  }
  state.counters["kept"] = static_cast<double>(kept);
  state.SetItemsProcessed(state.iterations() * total);
}
BENCHMARK(BM_MagCalibratorStream)->Arg(10000000)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// The two stages of calibrate mag apart, on a 10^6-sample tumble: the per-sample work of
// `add` (the li sums, the running fit's cells, the thinning), then `finish` on the 20k
// samples kept (start, screening, three candidate models, the polish, the covariances).
static void BM_MagCalibratorAdd(benchmark::State& state) {
  const Eigen::Matrix3Xd& x = tumble_mag(static_cast<int>(state.range(0)));
  constexpr Eigen::Index kBlock = 65536;
  for (auto _ : state) {
    MagCalibrator calibrator;
    for (Eigen::Index done = 0; done < x.cols(); done += kBlock) {
      calibrator.add(x.middleCols(done, std::min(kBlock, x.cols() - done)));
    }
    benchmark::DoNotOptimize(calibrator.kept());
  }
  state.SetItemsProcessed(state.iterations() * x.cols());
}
BENCHMARK(BM_MagCalibratorAdd)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

static void BM_MagCalibratorFinish(benchmark::State& state) {
  const Eigen::Matrix3Xd& x = tumble_mag(static_cast<int>(state.range(0)));
  MagCalibrator calibrator;
  calibrator.add(x);
  for (auto _ : state) {
    auto cal = calibrator.finish();
    if (!cal) state.SkipWithError(cal.error().message.c_str());
    benchmark::DoNotOptimize(cal);
  }
}
BENCHMARK(BM_MagCalibratorFinish)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

// calibrate mag's check of the angle between gravity and the field over a 10^6-sample
// tumble, for the fit and for li (as the CLI runs it).
static void BM_GravityFieldAngle(benchmark::State& state) {
  const auto& [a, h] = tumble_accel_mag(static_cast<int>(state.range(0)));
  const auto fit = fit_li(Sensor::magnetometer, h, {});
  if (!fit) {
    state.SkipWithError(fit.error().message.c_str());
    return;
  }
  for (auto _ : state) {
    auto angles = gravity_field_angles(a, h, {&*fit, &*fit});
    if (!angles) state.SkipWithError(angles.error().message.c_str());
    benchmark::DoNotOptimize(angles);
  }
}
BENCHMARK(BM_GravityFieldAngle)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

// The angles alone, for the fit and for li, over still samples found before.
static void BM_GravityFieldAnglesOfStill(benchmark::State& state) {
  const auto& [a, h] = tumble_accel_mag(static_cast<int>(state.range(0)));
  const auto fit = fit_li(Sensor::magnetometer, h, {});
  const auto still = find_still_samples(a);
  if (!fit || !still) {
    state.SkipWithError("no li fit or no still samples");
    return;
  }
  for (auto _ : state) {
    auto angles = gravity_field_angles(a, h, *still, {&*fit, &*fit});
    if (!angles) state.SkipWithError(angles.error().message.c_str());
    benchmark::DoNotOptimize(angles);
  }
  state.SetItemsProcessed(state.iterations() * 2 * static_cast<std::int64_t>(still->index.size()));
}
BENCHMARK(BM_GravityFieldAnglesOfStill)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

// calibrate mag's take-up of the samples its check may need, block by block as the reader
// hands them over (36,000 rows, a 4 MB block of the tumble CSV), then their still ones.
static void BM_StillSampleStream(benchmark::State& state) {
  const auto& [a, h] = tumble_accel_mag(static_cast<int>(state.range(0)));
  constexpr Eigen::Index kBlock = 36000;
  for (auto _ : state) {
    StillSampleStream kept;
    for (Eigen::Index done = 0; done < a.cols(); done += kBlock) {
      const Eigen::Index n = std::min(kBlock, a.cols() - done);
      kept.add(a.middleCols(done, n), h.middleCols(done, n), static_cast<std::size_t>(a.cols()));
    }
    auto still = kept.finish();
    if (!still) state.SkipWithError("the window missed the still samples");
    benchmark::DoNotOptimize(still);
  }
  state.SetItemsProcessed(state.iterations() * a.cols());
}
BENCHMARK(BM_StillSampleStream)->Arg(1000000)->Unit(benchmark::kMillisecond)->UseRealTime();

// calibrate imu on a 10-minute 100 Hz recording (30 s at rest, then 114 poses of 3 s
// joined by 2 s turns; accelerometer, gyroscope and magnetometer): the sweep of ten
// thresholds, the three fits and the alignment.
static void BM_ImuCalibration(benchmark::State& state) {
  sim::SimulationOptions o;
  o.scenario = sim::Scenario::imu;
  o.init_static_s = 30;
  o.poses = 114;
  o.gyro_scale = 0.03;
  o.gyro_misalignment = 0.01;
  static const io::Recording rec = sim::to_recording(*sim::simulate(o));
  for (auto _ : state) {
    auto cal = calibrate_imu(rec, {});
    if (!cal) state.SkipWithError(cal.error().message.c_str());
    benchmark::DoNotOptimize(cal);
  }
  state.counters["seconds"] = rec.time_s(rec.size() - 1);
}
BENCHMARK(BM_ImuCalibration)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace triax::bench
