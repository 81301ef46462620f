// Reading speed: bytes of CSV per second, one core and both.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>

#include "bench_data.hpp"
#include "triax/io/recording.hpp"
#include "triax/io/recording_writer.hpp"
#include "triax/sim/simulator.hpp"

namespace triax::bench {

const std::string& imu_csv(int rows) {
  static std::map<int, std::string> paths;
  auto it = paths.find(rows);
  if (it != paths.end()) return it->second;
  sim::SimulationOptions o = sim::worst_case(sim::Scenario::tumble, 1);
  o.duration_s = rows / o.rate_hz + 2;
  auto simulation = sim::simulate(o);
  io::Recording rec = sim::to_recording(*simulation);
  for (auto& s : rec.sensors) s = s->leftCols(rows).eval();
  rec.t_ns.resize(static_cast<std::size_t>(rows));
  const std::string path =
      (std::filesystem::temp_directory_path() / ("triax-bench-" + std::to_string(rows) + "-7g.csv")).string();
  (void)io::write_recording_csv(path, rec, 7);  // float32-like precision, as loggers write
  return paths[rows] = path;
}

const Eigen::Matrix3Xd& tumble_mag(int rows) {
  static std::map<int, Eigen::Matrix3Xd> data;
  auto it = data.find(rows);
  if (it != data.end()) return it->second;
  sim::SimulationOptions o = sim::worst_case(sim::Scenario::tumble, 1);
  o.duration_s = rows / o.rate_hz + 2;
  o.sensors[Sensor::accelerometer] = o.sensors[Sensor::gyroscope] = false;
  auto simulation = sim::simulate(o);
  return data[rows] = simulation->readings[Sensor::magnetometer]->leftCols(rows);
}

const std::pair<Eigen::Matrix3Xd, Eigen::Matrix3Xd>& tumble_accel_mag(int rows) {
  static std::map<int, std::pair<Eigen::Matrix3Xd, Eigen::Matrix3Xd>> data;
  auto it = data.find(rows);
  if (it != data.end()) return it->second;
  sim::SimulationOptions o = sim::worst_case(sim::Scenario::tumble, 1);
  o.duration_s = rows / o.rate_hz + 2;
  o.sensors[Sensor::gyroscope] = false;
  auto simulation = sim::simulate(o);
  return data[rows] = {simulation->readings[Sensor::accelerometer]->leftCols(rows),
                       simulation->readings[Sensor::magnetometer]->leftCols(rows)};
}

static void BM_ReadImuCsv(benchmark::State& state) {
  const std::string& path = imu_csv(static_cast<int>(state.range(0)));
  io::LoadOptions options;
  options.threads = static_cast<int>(state.range(1));
  const auto bytes = static_cast<std::int64_t>(std::filesystem::file_size(path));
  for (auto _ : state) {
    auto rec = io::load_recording(path, options);
    if (!rec) state.SkipWithError(rec.error().message.c_str());
    benchmark::DoNotOptimize(rec);
  }
  state.SetBytesProcessed(state.iterations() * bytes);
  state.counters["MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(BM_ReadImuCsv)->Args({1000000, 1})->Args({1000000, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

// The parser alone: every value parsed and checked, nothing stored.
static void BM_ParseOnly(benchmark::State& state) {
  const std::string& path = imu_csv(static_cast<int>(state.range(0)));
  auto format = io::inspect_text(path);
  io::ReadOptions options;
  for (int c = 0; c < 10; ++c) options.columns.push_back(c);
  options.threads = static_cast<int>(state.range(1));
  options.sink.reserve = [](std::size_t, std::size_t) {};
  options.sink.store = [](const std::vector<io::BlockColumn>& block, std::size_t, std::size_t) {
    benchmark::DoNotOptimize(block.data());
  };
  const auto bytes = static_cast<std::int64_t>(std::filesystem::file_size(path));
  for (auto _ : state) {
    auto table = io::read_text_table(*format, options);
    if (!table) state.SkipWithError(table.error().message.c_str());
  }
  state.SetBytesProcessed(state.iterations() * bytes);
}
BENCHMARK(BM_ParseOnly)->Args({1000000, 1})->Args({1000000, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace triax::bench
