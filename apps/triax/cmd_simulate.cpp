// triax simulate SCENARIO --seed N -o REC.csv --truth TRUTH.json
#include <fmt/format.h>

#include <memory>

#include "cli_common.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/recording_writer.hpp"
#include "triax/sim/simulator.hpp"

namespace triax::cli {

Command add_simulate_command(CLI::App& root) {
  struct Flags {
    std::string scenario;
    std::string output, truth;
    std::string sensors = "accel,gyro,mag";
    bool worst_case = false;
    sim::SimulationOptions o;
  };
  auto f = std::make_shared<Flags>();
  sim::SimulationOptions& defaults = f->o;
  CLI::App* app = root.add_subcommand("simulate", "Write a seeded recording with known calibration truth");
  app->footer(
      "Scenarios: six-position, multi-position, tumble, imu.\n"
      "Example: triax simulate tumble --seed 3 --worst-case -o tumble.csv --truth truth.json");
  app->add_option("SCENARIO", f->scenario, "six-position, multi-position, tumble or imu")->required();
  app->add_option("-o,--output", f->output, "Recording to write (CSV)")->required();
  app->add_option("--truth", f->truth, "Write the true calibration here (CAL.json format)");
  app->add_option("--seed", defaults.seed, "Random seed")->capture_default_str();
  app->add_option("--sensors", f->sensors, "Sensors to write")->capture_default_str();
  app->add_flag("--worst-case", f->worst_case, "The paper's worst case: 150 uT hard iron, +-25 % soft iron");
  app->add_option("--rate", defaults.rate_hz, "Sample rate, Hz")->capture_default_str();
  app->add_option("--poses", defaults.poses, "Number of still poses (0: the scenario's default)")
      ->capture_default_str();
  app->add_option("--pose-time", defaults.pose_s, "Still time per pose, s")->capture_default_str();
  app->add_option("--move-time", defaults.move_s, "Time of each rotation, s")->capture_default_str();
  app->add_option("--init-static", defaults.init_static_s, "Initial still time, s (imu: 30)");
  app->add_option("--duration", defaults.duration_s, "Length of a tumble, s")->capture_default_str();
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
  app->add_option("--hard-iron", defaults.hard_iron, "Magnetometer offset length, uT")->capture_default_str();
  app->add_option("--soft-iron", defaults.soft_iron, "Magnetometer relative semi-axis deviation bound")
      ->capture_default_str();
  return {app, [f, app]() -> int {
            const auto scenario = sim::scenario_from_string(f->scenario);
            if (!scenario) {
              return fail(Error{
                  fmt::format("scenario \"{}\": expected six-position, multi-position, tumble or imu", f->scenario)});
            }
            sim::SimulationOptions o = f->o;
            o.scenario = *scenario;
            if (f->worst_case) {
              if (app->count("--hard-iron") == 0) o.hard_iron = 150.0;
              if (app->count("--soft-iron") == 0) o.soft_iron = 0.25;
            }
            if (*scenario == sim::Scenario::imu && app->count("--init-static") == 0) o.init_static_s = 30.0;
            for (bool& s : o.sensors) s = false;
            std::string list = f->sensors + ",";
            for (std::size_t pos = 0, comma; (comma = list.find(',', pos)) != std::string::npos; pos = comma + 1) {
              const std::string name = list.substr(pos, comma - pos);
              if (name.empty()) continue;
              const auto s = sensor_from_string(name);
              if (!s) return fail(Error{fmt::format("--sensors: \"{}\" is not accel, gyro or mag", name)});
              o.sensors[static_cast<int>(*s)] = true;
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
            fmt::print("{}: {} scenario, seed {}, {} samples ({:.1f} s at {:.6g} Hz), {} still poses{}\n", f->output,
                       f->scenario, o.seed, rec.size(), static_cast<double>(rec.size()) / o.rate_hz, o.rate_hz,
                       simulation->still.size(), f->truth.empty() ? "" : fmt::format("; truth in {}", f->truth));
            return kExitOk;
          }};
}

}  // namespace triax::cli
