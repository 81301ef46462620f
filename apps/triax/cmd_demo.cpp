// triax demo: a simulated worst-case recording calibrated end to end, with the
// before/after tables of the paper (Tables 1 and 2) and the error against the truth.
#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "cli_common.hpp"
#include "triax/fit/calibrate.hpp"
#include "triax/io/calibration_json.hpp"
#include "triax/io/recording_writer.hpp"
#include "triax/sim/simulator.hpp"

namespace triax::cli {
namespace {

double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

}  // namespace

Command add_demo_command(CLI::App& root) {
  struct Flags {
    std::uint64_t seed = 1;
    std::string out_dir;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* app = root.add_subcommand("demo", "Calibrate a simulated worst-case recording end to end");
  app->footer("Example: triax demo --seed 7 --out-dir demo/");
  app->add_option("--seed", f->seed, "Random seed")->capture_default_str();
  app->add_option("--out-dir", f->out_dir, "Also write the recordings, calibrations and truths here");
  return {
      app, [f]() -> int {
        // Accelerometer and gyroscope: the paper's six positions. Magnetometer: a tumble
        // with the paper's worst case of 150 uT hard iron and +-25 % soft iron.
        sim::SimulationOptions six = sim::worst_case(sim::Scenario::six_position, f->seed);
        six.sensors[Sensor::magnetometer] = false;
        sim::SimulationOptions tumble = sim::worst_case(sim::Scenario::tumble, f->seed + 1);
        tumble.sensors[Sensor::accelerometer] = tumble.sensors[Sensor::gyroscope] = false;
        auto six_sim = sim::simulate(six);
        if (!six_sim) return fail(six_sim.error());
        auto tumble_sim = sim::simulate(tumble);
        if (!tumble_sim) return fail(tumble_sim.error());
        const io::Recording six_rec = sim::to_recording(*six_sim, "six-position.csv");
        const io::Recording tumble_rec = sim::to_recording(*tumble_sim, "tumble.csv");

        fmt::print(out_stream(),
                   "triax demo (seed {}): simulated IMU, accel noise {} g, gyro noise {} rad/s, mag noise {} uT,\n"
                   "hard iron {} uT, soft iron +-{:.0f} %, field {} uT\n\n",
                   f->seed, six.accel_noise, six.gyro_noise, tumble.mag_noise, tumble.hard_iron, 100 * tumble.soft_iron,
                   tumble.field);

        CalibrateOptions co;
        io::CalibrationFile cal;
        for (auto [rec, sensor] : {std::pair{&six_rec, Sensor::accelerometer}, std::pair{&six_rec, Sensor::gyroscope},
                                   std::pair{&tumble_rec, Sensor::magnetometer}}) {
          co.fit.reference = sensor == Sensor::accelerometer ? 1.0 : 0.0;
          co.fit.unit = sensor == Sensor::accelerometer ? "g" : sensor == Sensor::gyroscope ? "rad/s" : "uT";
          auto run = calibrate(*rec, sensor, co);
          if (!run) return fail(run.error());
          cal[sensor] = run->calibration;
        }
        co.fit.reference = 1.0;
        auto table1 = compare_methods(six_rec, Sensor::accelerometer, co);
        if (!table1) return fail(table1.error());
        co.fit.reference = 0.0;
        auto table2 = compare_methods(tumble_rec, Sensor::magnetometer, co);
        if (!table2) return fail(table2.error());
        fmt::print(out_stream(), "Table 1: accelerometer, six-position recording ({} s)\n{}", six_rec.size() / 100,
                   comparison_text(*table1));
        fmt::print(out_stream(), "Table 2: magnetometer, tumble ({} s)\n{}", tumble_rec.size() / 100,
                   comparison_text(*table2));

        const auto& ta = *six_sim->truth[Sensor::accelerometer];
        const auto& tg = *six_sim->truth[Sensor::gyroscope];
        const auto& tm = *tumble_sim->truth[Sensor::magnetometer];
        const auto& ca = *cal[Sensor::accelerometer];
        const auto& cg = *cal[Sensor::gyroscope];
        const auto& cm = *cal[Sensor::magnetometer];
        fmt::print(out_stream(), "Recovered against the truth (method chosen by auto):\n");
        fmt::print(out_stream(), "  accelerometer ({}): max |A - A_true| = {:.2e}, max |b - b_true| = {:.2e} g\n",
                   ca.method, max_abs(ca.A - ta.A), max_abs(ca.b - ta.b));
        fmt::print(out_stream(), "  gyroscope ({}):       max |b - b_true| = {:.2e} rad/s\n", cg.method,
                   max_abs(cg.b - tg.b));
        fmt::print(out_stream(),
                   "  magnetometer ({}): max |A^T A - A_true^T A_true| / H^2 = {:.2e}, max |b - b_true| = {:.3f} uT "
                   "(|b_true| = {:.0f} uT), H = {:.3f} uT (true {})\n",
                   cm.method,
                   max_abs(cm.A.transpose() * cm.A -
                           tm.A.transpose() * tm.A * (cm.reference * cm.reference) / (tm.reference * tm.reference)) /
                       (cm.reference * cm.reference),
                   max_abs(cm.b - tm.b), tm.b.norm(), cm.reference, tm.reference);

        if (!f->out_dir.empty()) {
          std::error_code ec;
          std::filesystem::create_directories(f->out_dir, ec);
          if (ec) return fail(Error{fmt::format("{}: cannot create: {}", f->out_dir, ec.message())});
          const std::filesystem::path dir(f->out_dir);
          io::CalibrationFile truth;
          truth[Sensor::accelerometer] = ta;
          truth[Sensor::gyroscope] = tg;
          truth[Sensor::magnetometer] = tm;
          for (const auto& s : {io::write_recording_csv((dir / "six-position.csv").string(), six_rec),
                                io::write_recording_csv((dir / "tumble.csv").string(), tumble_rec),
                                io::write_calibration((dir / "cal.json").string(), cal),
                                io::write_calibration((dir / "truth.json").string(), truth)}) {
            if (!s) return fail(s.error());
          }
          fmt::print(out_stream(), "\nwritten: {0}/six-position.csv {0}/tumble.csv {0}/cal.json {0}/truth.json\n",
                     f->out_dir);
        }
        return kExitOk;
      }};
}

}  // namespace triax::cli
