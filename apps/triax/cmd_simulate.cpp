// triax simulate SCENARIO --seed N -o REC.csv --truth TRUTH.json
#include <fmt/format.h>

#include <cstdlib>
#include <memory>

#include "cli_common.hpp"
#include "triax/io/atomic_file.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/npy.hpp"
#include "triax/io/recording_writer.hpp"
#include "triax/noise/noise_sim.hpp"
#include "triax/sim/simulator.hpp"
#include "triax/sim/thermal_simulator.hpp"

namespace triax::cli {

namespace {

// `triax simulate noise`: a still rate sensor with chosen IEEE 952 coefficients.
template <class Flags>
int simulate_noise_file(const Flags& f, double duration_s) {
  NoiseSimOptions o;
  o.seed = f.o.seed;
  o.rate_hz = f.o.rate_hz;
  o.coefficients = f.noise;
  if (!f.filter.empty()) {
    // KIND:VALUE, as moving-average:4 or lowpass:20.
    const auto colon = f.filter.find(':');
    const std::string kind = f.filter.substr(0, colon);
    char* end = nullptr;
    const std::string value = colon == std::string::npos ? "" : f.filter.substr(colon + 1);
    o.filter_value = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0') {
      return fail(Error{fmt::format("--filter {}: expected moving-average:SAMPLES or lowpass:HZ", f.filter)});
    }
    if (kind == "moving-average") {
      o.filter = SensorFilter::moving_average;
    } else if (kind == "lowpass") {
      o.filter = SensorFilter::low_pass;
    } else {
      return fail(Error{fmt::format("--filter {}: expected moving-average:SAMPLES or lowpass:HZ", f.filter)});
    }
  }
  if (!(duration_s > 0) || !(o.rate_hz > 0)) return fail(Error{"--duration and --rate must be > 0"});
  o.samples = static_cast<std::size_t>(std::llround(duration_s * o.rate_hz));
  const auto sensor = sensor_from_string(f.sensors.substr(0, f.sensors.find(',')));
  const Sensor s = sensor && f.sensors.find(',') == std::string::npos ? *sensor : Sensor::gyroscope;
  auto y = simulate_noise(o);
  if (!y) return fail(y.error());
  const auto n = static_cast<std::size_t>(y->cols());
  if (io::is_npy_path(f.output)) {
    auto status = io::write_npy(f.output, n, 4, [&](std::size_t i, double* out) {
      out[0] = static_cast<double>(i) / o.rate_hz;
      for (int k = 0; k < 3; ++k) out[k + 1] = (*y)(k, static_cast<Eigen::Index>(i));
    });
    if (!status) return fail(status.error());
  } else {
    io::Recording rec;
    rec.path = f.output;
    rec.rate_hz = o.rate_hz;
    for (std::size_t i = 0; i < n; ++i) rec.t_ns.push_back(std::llround(static_cast<double>(i) * 1e9 / o.rate_hz));
    rec.sensors[s] = std::move(*y);
    if (auto status = io::write_recording_csv(f.output, rec); !status) return fail(status.error());
  }
  if (!f.truth.empty()) {
    nlohmann::json j;
    j["rate_hz"] = o.rate_hz;
    j["samples"] = n;
    j["seed"] = o.seed;
    for (NoiseTerm t : kNoiseTerms) j["noise"][std::string(to_string(t))] = o.coefficients[t];
    if (!f.filter.empty()) j["filter"] = f.filter;
    if (auto status = io::write_file_atomically(f.truth, j.dump(2) + "\n"); !status) return fail(status.error());
  }
  fmt::print(out_stream(), "{}: still {} noise, seed {}, {} samples ({:.0f} s at {:.6g} Hz)\n", f.output, to_string(s),
             o.seed, n, duration_s, o.rate_hz);
  return kExitOk;
}

// `triax simulate thermal`: a still IMU warming up and cooling down.
int simulate_thermal_file(const sim::ThermalSimulationOptions& o, const std::string& output, const std::string& truth) {
  auto simulation = sim::simulate_thermal(o);
  if (!simulation) return fail(simulation.error());
  simulation->recording.path = output;
  if (auto s = io::write_recording_csv(output, simulation->recording); !s) return fail(s.error());
  if (!truth.empty()) {
    // The static truth holds the bias at T_ref, the thermal truth its change from there.
    io::CalibrationFile file;
    file[Sensor::accelerometer] = simulation->accel_truth;
    file[Sensor::gyroscope] = simulation->gyro_truth;
    file[Sensor::accelerometer]->temperature = simulation->accel_thermal.T_ref;
    file[Sensor::gyroscope]->temperature = simulation->gyro_thermal.T_ref;
    file.thermal[Sensor::accelerometer] = simulation->accel_thermal;
    file.thermal[Sensor::gyroscope] = simulation->gyro_thermal;
    if (auto s = io::write_calibration(truth, file); !s) return fail(s.error());
  }
  fmt::print(out_stream(),
             "{}: thermal scenario, seed {}, {} samples ({:.0f} s at {:.6g} Hz), {:g} to {:g} deg C and back{}\n",
             output, o.seed, simulation->recording.size(), o.duration_s, o.rate_hz, o.T_start, o.T_peak,
             truth.empty() ? "" : fmt::format("; truth in {}", truth));
  return kExitOk;
}

}  // namespace

Command add_simulate_command(CLI::App& root) {
  struct Flags {
    std::string scenario;
    std::string output, truth;
    std::string sensors = "accel,gyro,mag";
    bool worst_case = false;
    bool fixed_yaw = false;
    sim::SimulationOptions o;
    NoiseCoefficients noise;
    std::string filter;
    sim::ThermalSimulationOptions thermal;
    double turn_at = 0.0;
    bool clockwise = false;
  };
  auto f = std::make_shared<Flags>();
  sim::SimulationOptions& defaults = f->o;
  CLI::App* app = root.add_subcommand("simulate", "Write a seeded recording with known calibration truth");
  app->footer(
      "Scenarios: six-position, multi-position, tumble, imu, ferraris (six faces and a revolution about each axis, "
      "in steps with pauses), noise (a still sensor; .csv or .npy), thermal (a still IMU warming up and cooling "
      "down, with a temperature column).\n"
      "Example: triax simulate tumble --seed 3 --worst-case -o tumble.csv --truth truth.json\n"
      "         triax simulate noise --white 0.001 --rrw 1e-4 --duration 7200 -o still.npy\n"
      "         triax simulate thermal --seed 1 -o warm.csv --truth truth.json");
  app->add_option("SCENARIO", f->scenario, "six-position, multi-position, tumble, imu, ferraris, noise or thermal")
      ->required();
  app->add_option("-o,--output", f->output, "Recording to write (CSV)")->required();
  app->add_option("--truth", f->truth, "Write the true calibration here (CAL.json format)");
  app->add_option("--seed", defaults.seed, "Random seed")->capture_default_str();
  app->add_option("--sensors", f->sensors, "Sensors to write")->capture_default_str();
  app->add_flag("--worst-case", f->worst_case, "The paper's worst case: 150 uT hard iron, +-25 % soft iron");
  app->add_flag("--fixed-yaw", f->fixed_yaw,
                "six-position: one yaw for all poses, so the turns between them are the shortest");
  app->add_option("--rate", defaults.rate_hz, "Sample rate, Hz")->capture_default_str();
  app->add_option("--poses", defaults.poses, "Number of still poses (0: the scenario's default)")
      ->capture_default_str();
  app->add_option("--pose-time", defaults.pose_s, "Still time per pose, s")->capture_default_str();
  app->add_option("--move-time", defaults.move_s, "Time of each rotation, s")->capture_default_str();
  app->add_option("--init-static", defaults.init_static_s, "Initial still time, s (imu: 30)");
  app->add_option("--duration", defaults.duration_s, "Length of a tumble, s (noise and thermal: 3600)")
      ->capture_default_str();
  app->add_option("--gravity", defaults.gravity, "Gravity in the accelerometer's unit")->capture_default_str();
  app->add_option("--field", defaults.field, "Field strength, uT")->capture_default_str();
  app->add_option("--accel-noise", defaults.accel_noise, "Accelerometer noise per axis, in g")->capture_default_str();
  app->add_option("--gyro-noise", defaults.gyro_noise, "Gyroscope noise per axis, rad/s")->capture_default_str();
  app->add_option("--mag-noise", defaults.mag_noise, "Magnetometer noise per axis, uT")->capture_default_str();
  app->add_option("--accel-bias", defaults.accel_bias, "Accelerometer bias bound per axis, in g")
      ->capture_default_str();
  app->add_option("--accel-scale", defaults.accel_scale, "Accelerometer relative scale error bound")
      ->capture_default_str();
  app->add_option("--accel-misalignment", defaults.accel_misalignment, "Accelerometer misalignment bound, rad")
      ->capture_default_str();
  app->add_option("--gyro-bias", defaults.gyro_bias, "Gyroscope bias bound per axis, rad/s")->capture_default_str();
  app->add_option("--gyro-scale", defaults.gyro_scale, "Gyroscope relative scale error bound (imu: 0.03, else 0)");
  app->add_option("--gyro-misalignment", defaults.gyro_misalignment,
                  "Gyroscope misalignment bound, rad (imu: 0.01, else 0)");
  app->add_option("--hard-iron", defaults.hard_iron, "Magnetometer offset length, uT")->capture_default_str();
  app->add_option("--soft-iron", defaults.soft_iron, "Magnetometer relative semi-axis deviation bound")
      ->capture_default_str();
  app->add_option("--white", f->noise[NoiseTerm::random_walk], "noise: rate white noise density N, unit/sqrt(Hz)");
  app->add_option("--bias-instability", f->noise[NoiseTerm::bias_instability],
                  "noise: bias instability B (flicker), unit");
  app->add_option("--rrw", f->noise[NoiseTerm::rate_random_walk], "noise: rate random walk K, unit*sqrt(Hz)");
  app->add_option("--quantization", f->noise[NoiseTerm::quantization], "noise: quantisation Q, unit*s");
  app->add_option("--ramp", f->noise[NoiseTerm::rate_ramp], "noise: rate ramp R, unit/s");
  app->add_option("--filter", f->filter,
                  "noise: the sensor's own filter, moving-average:SAMPLES (a decimation filter that long) or "
                  "lowpass:HZ (first order)");
  app->add_option("--temp-start", f->thermal.T_start, "thermal: first and last temperature, deg C")
      ->capture_default_str();
  app->add_option("--temp-peak", f->thermal.T_peak, "thermal: temperature at half time, deg C")->capture_default_str();
  app->add_option("--thermal-order", f->thermal.order, "thermal: order of the true polynomials")->capture_default_str();
  app->add_option("--bumps", f->thermal.bumps, "thermal: wobbles of 2 s that come back to the same orientation")
      ->capture_default_str();
  app->add_option("--turn-at", f->turn_at, "thermal: turn by 30 deg at this time, s (to be refused)");
  app->add_flag("--moving", f->thermal.moving, "thermal: turn throughout (to be refused)");
  app->add_flag("--clockwise", f->clockwise, "ferraris: the revolutions clockwise seen from above");
  app->add_option("--steps", defaults.ferraris_steps, "ferraris: steps of each revolution, with pauses between")
      ->capture_default_str();
  app->add_option("--end-error", defaults.ferraris_end_error_deg,
                  "ferraris: how far each revolution ends from where it started, degrees (standard deviation)")
      ->capture_default_str();
  return {app, [f, app]() -> int {
            if (f->scenario == "thermal") {
              sim::ThermalSimulationOptions o = f->thermal;
              o.seed = f->o.seed;
              o.rate_hz = f->o.rate_hz;
              if (app->count("--duration")) o.duration_s = f->o.duration_s;
              if (app->count("--accel-noise")) o.accel_noise = f->o.accel_noise;
              if (app->count("--gyro-noise")) o.gyro_noise = f->o.gyro_noise;
              if (app->count("--turn-at")) o.turn_at_s = f->turn_at;
              return simulate_thermal_file(o, f->output, f->truth);
            }
            if (f->scenario == "noise")
              return simulate_noise_file(*f, app->count("--duration") ? f->o.duration_s : 3600.0);
            const auto scenario = sim::scenario_from_string(f->scenario);
            if (!scenario) {
              return fail(Error{fmt::format(
                  "scenario \"{}\": expected six-position, multi-position, tumble, imu, ferraris, noise or thermal",
                  f->scenario)});
            }
            sim::SimulationOptions o = f->o;
            o.scenario = *scenario;
            o.random_yaw = !f->fixed_yaw;
            if (f->worst_case) {
              if (app->count("--hard-iron") == 0) o.hard_iron = 150.0;
              if (app->count("--soft-iron") == 0) o.soft_iron = 0.25;
            }
            o.ferraris_sense = f->clockwise ? -1 : 1;
            if (*scenario == sim::Scenario::imu || *scenario == sim::Scenario::ferraris) {
              // The full IMU calibration and the known turns recover the gyroscope's scale and misalignment too.
              if (app->count("--init-static") == 0) o.init_static_s = 30.0;
              if (app->count("--gyro-scale") == 0) o.gyro_scale = 0.03;
              if (app->count("--gyro-misalignment") == 0) o.gyro_misalignment = 0.01;
            }
            for (bool& s : o.sensors) s = false;
            std::string list = f->sensors + ",";
            for (std::size_t pos = 0, comma; (comma = list.find(',', pos)) != std::string::npos; pos = comma + 1) {
              const std::string name = list.substr(pos, comma - pos);
              if (name.empty()) continue;
              const auto s = sensor_from_string(name);
              if (!s) return fail(Error{fmt::format("--sensors: \"{}\" is not accel, gyro or mag", name)});
              o.sensors[*s] = true;
            }
            auto simulation = sim::simulate(o);
            if (!simulation) return fail(simulation.error());
            const io::Recording rec = sim::to_recording(*simulation, f->output);
            if (auto s = io::write_recording_csv(f->output, rec); !s) return fail(s.error());
            if (!f->truth.empty()) {
              io::CalibrationFile truth;
              truth.sensors = simulation->truth;
              if (auto s = io::write_calibration(f->truth, truth); !s) return fail(s.error());
            }
            fmt::print(out_stream(), "{}: {} scenario, seed {}, {} samples ({:.1f} s at {:.6g} Hz), {} still poses{}\n",
                       f->output, f->scenario, o.seed, rec.size(), static_cast<double>(rec.size()) / o.rate_hz,
                       o.rate_hz, simulation->still.size(),
                       f->truth.empty() ? "" : fmt::format("; truth in {}", f->truth));
            return kExitOk;
          }};
}

}  // namespace triax::cli
