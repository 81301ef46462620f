// Each target's file applied with that system's own formula, reimplemented here from its
// source (cited beside each), gives triax's calibrated values for what the target holds; what
// it does not hold is named, with the error computed.
#include "triax/io/parameter_export.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "test_helpers.hpp"
#include "triax/io/sensor_correction.hpp"
#include "triax/sim/random.hpp"

namespace triax::io {
namespace {

Eigen::Matrix3d near_identity(sim::Random& rng, double spread) {
  Eigen::Matrix3d A;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) A(r, c) = (r == c ? 1.0 : 0.0) + rng.uniform(-spread, spread);
  }
  return A;
}

Eigen::Vector3d random_vector(sim::Random& rng, double scale) {
  return {rng.uniform(-scale, scale), rng.uniform(-scale, scale), rng.uniform(-scale, scale)};
}

Calibration calibration(Sensor sensor, const Eigen::Matrix3d& A, const Eigen::Vector3d& b, double reference,
                        const std::string& unit, const std::string& input_unit) {
  Calibration c;
  c.sensor = sensor;
  c.A = A;
  c.b = b;
  c.reference = reference;
  c.unit = unit;
  c.input_unit = input_unit;
  return c;
}

// Raw readings of the calibration's own model: x = A^-1 y + b over directions y of |y| = R.
std::vector<Eigen::Vector3d> readings(sim::Random& rng, const Calibration& c, double R, int n = 200) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d y(rng.normal(), rng.normal(), rng.normal());
    out.push_back(c.A.inverse() * (R * y.normalized()) + c.b);
  }
  return out;
}

void expect_relative(const Eigen::Vector3d& got, const Eigen::Vector3d& want, double tolerance = 1e-6) {
  EXPECT_LE((got - want).norm(), tolerance * want.norm()) << got.transpose() << " vs " << want.transpose();
}

std::string exported(const CalibrationFile& file, ExportTarget target, const ExportOptions& options = {}) {
  auto sensors = target_sensors(file, target, options);
  EXPECT_TRUE(sensors) << sensors.error().message;
  if (!sensors) return "";
  std::vector<DroppedError> errors;
  for (const auto& s : *sensors) errors.push_back(error_over_orientations(s));
  return render_export(target, *sensors, errors, options, "test");
}

// NAME,VALUE lines (Mission Planner's .param), '#' comments.
std::map<std::string, double> ardupilot_params(const std::string& text) {
  std::map<std::string, double> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto comma = line.find(',');
    out[line.substr(0, comma)] = std::stod(line.substr(comma + 1));
  }
  return out;
}

// QGroundControl's "vehicle component name value type", tab-separated.
std::map<std::string, double> px4_params(const std::string& text) {
  std::map<std::string, double> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string vehicle, component, name, value;
    fields >> vehicle >> component >> name >> value;
    out[name] = std::stod(value);
  }
  return out;
}

Eigen::Vector3d vec(const std::map<std::string, double>& p, const std::string& before, const std::string& after) {
  return {p.at(before + "X" + after), p.at(before + "Y" + after), p.at(before + "Z" + after)};
}

// ArduPilot, libraries/AP_InertialSensor/AP_InertialSensor_Backend.cpp,
// _rotate_and_correct_accel: accel -= offset; accel.x *= scale.x ... (rotation aside).
Eigen::Vector3d ardupilot_accel(const std::map<std::string, double>& p, const Eigen::Vector3d& d) {
  Eigen::Vector3d a = d - Eigen::Vector3d(p.at("INS_ACCOFFS_X"), p.at("INS_ACCOFFS_Y"), p.at("INS_ACCOFFS_Z"));
  return a.cwiseProduct(Eigen::Vector3d(p.at("INS_ACCSCAL_X"), p.at("INS_ACCSCAL_Y"), p.at("INS_ACCSCAL_Z")));
}

// libraries/AP_Compass/AP_Compass_Backend.cpp, correct_field: mag += offsets; if
// have_scale_factor (within [1/1.5, 1.5]) mag *= scale_factor; mag = mat * mag with mat from the
// diagonals and off-diagonals.
Eigen::Vector3d ardupilot_mag(const std::map<std::string, double>& p, const std::string& n, const Eigen::Vector3d& d) {
  Eigen::Vector3d m = d + Eigen::Vector3d(p.at("COMPASS_OFS" + n + "_X"), p.at("COMPASS_OFS" + n + "_Y"),
                                          p.at("COMPASS_OFS" + n + "_Z"));
  const double s = p.at("COMPASS_SCALE" + n);
  if (s >= 1 / 1.5 && s <= 1.5) m *= s;
  const auto dia = [&](char a) { return p.at("COMPASS_DIA" + n + "_" + a); };
  const auto odi = [&](char a) { return p.at("COMPASS_ODI" + n + "_" + a); };
  Eigen::Matrix3d mat;
  mat << dia('X'), odi('X'), odi('Y'), odi('X'), dia('Y'), odi('Z'), odi('Y'), odi('Z'), dia('Z');
  return mat * m;
}

TEST(ParameterExport, ArduPilotReproducesWhatItHolds) {
  sim::Random rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    CalibrationFile file;
    // What ArduPilot holds: a diagonal accelerometer, an offset gyroscope, a symmetric
    // magnetometer. Fitted in g and counts of 0.1 mGauss to check the units too.
    const Eigen::Matrix3d acc_A = near_identity(rng, 0.03).diagonal().asDiagonal();
    file[Sensor::accelerometer] =
        calibration(Sensor::accelerometer, acc_A / 9.80665, random_vector(rng, 0.5), 1.0, "g", "m/s^2");
    file[Sensor::gyroscope] =
        calibration(Sensor::gyroscope, Eigen::Matrix3d::Identity(), random_vector(rng, 0.02), 0.0, "rad/s", "rad/s");
    Eigen::Matrix3d S = near_identity(rng, 0.1);
    S = (S + S.transpose()).eval() / 2;
    // Raw nT (a radius near 50000), calibrated to gauss: A near 1e-5 I.
    file[Sensor::magnetometer] =
        calibration(Sensor::magnetometer, S * 1e-5, random_vector(rng, 2000), 0.5, "gauss", "nT");
    ExportOptions options;
    options.instance = trial % 3;
    const std::string text = exported(file, ExportTarget::ardupilot, options);
    const auto p = ardupilot_params(text);
    const std::string n = options.instance == 0 ? "" : std::to_string(options.instance + 1);
    EXPECT_TRUE(p.count("COMPASS_OFS" + n + "_X")) << text;
    if (options.instance == 0) {
      for (const auto& x : readings(rng, *file[Sensor::accelerometer], 1.0)) {
        // The firmware reads m/s^2 (the raw unit here) and gives m/s^2: triax's g times 9.80665.
        expect_relative(ardupilot_accel(p, x), 9.80665 * file[Sensor::accelerometer]->apply(x));
      }
      for (const auto& w : readings(rng, *file[Sensor::gyroscope], 1.0)) {
        expect_relative(w - Eigen::Vector3d(p.at("INS_GYROFFS_X"), p.at("INS_GYROFFS_Y"), p.at("INS_GYROFFS_Z")),
                        file[Sensor::gyroscope]->apply(w));
      }
    } else {
      EXPECT_TRUE(p.count(fmt::format("INS_ACC{}OFFS_X", n)) && p.count(fmt::format("INS_GYR{}OFFS_Z", n))) << text;
    }
    // Raw nT to ArduPilot's mGauss (1 mGauss = 100 nT); the output in mGauss (1 gauss = 1000).
    for (const auto& x : readings(rng, *file[Sensor::magnetometer], 0.5)) {
      expect_relative(ardupilot_mag(p, n, x / 100), 1000 * file[Sensor::magnetometer]->apply(x));
    }
    EXPECT_EQ(text.find("not held"), std::string::npos) << text;
  }
}

// PX4, src/lib/sensor_calibration/: Accelerometer::Correct (data - offset).emult(scale),
// Gyroscope::Correct data - offset, Magnetometer::Correct scale * (data - offset), the scale
// symmetric from XSCALE.. and XODIAG (xy), YODIAG (xz), ZODIAG (yz) (set_offdiagonal).
TEST(ParameterExport, Px4ReproducesWhatItHolds) {
  sim::Random rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    CalibrationFile file;
    file[Sensor::accelerometer] = calibration(Sensor::accelerometer, near_identity(rng, 0.03).diagonal().asDiagonal(),
                                              random_vector(rng, 0.5), 9.80665, "m/s^2", "m/s^2");
    file[Sensor::gyroscope] = calibration(Sensor::gyroscope, Eigen::Matrix3d::Identity(), random_vector(rng, 1.0), 0.0,
                                          "input units", "deg/s");
    Eigen::Matrix3d S = near_identity(rng, 0.1);
    S = (S + S.transpose()).eval() / 2;
    file[Sensor::magnetometer] = calibration(Sensor::magnetometer, S, random_vector(rng, 20), 48, "input units", "uT");
    ExportOptions options;
    options.instance = trial % 3;
    const int acc = options.instance;
    const auto p = px4_params(exported(file, ExportTarget::px4, options));
    const std::string a = fmt::format("CAL_ACC{}_", acc), g = fmt::format("CAL_GYRO{}_", acc),
                      m = fmt::format("CAL_MAG{}_", acc);
    for (const auto& x : readings(rng, *file[Sensor::accelerometer], 9.80665)) {
      expect_relative((x - vec(p, a, "OFF")).cwiseProduct(vec(p, a, "SCALE")), file[Sensor::accelerometer]->apply(x));
    }
    // deg/s in, rad/s out.
    for (const auto& w : readings(rng, *file[Sensor::gyroscope], 30)) {
      expect_relative(w * M_PI / 180 - vec(p, g, "OFF"), file[Sensor::gyroscope]->apply(w) * M_PI / 180);
    }
    Eigen::Matrix3d scale;
    const Eigen::Vector3d diag = vec(p, m, "SCALE"), off = vec(p, m, "ODIAG");
    scale << diag[0], off[0], off[1], off[0], diag[1], off[2], off[1], off[2], diag[2];
    // uT in, gauss out (1 gauss = 100 uT).
    for (const auto& x : readings(rng, *file[Sensor::magnetometer], 48)) {
      expect_relative(scale * (x / 100 - vec(p, m, "OFF")), file[Sensor::magnetometer]->apply(x) / 100);
    }
  }
}

// A random cubic bias against temperature over [T_min, T_max], in the sensor's raw unit.
ThermalCalibration thermal(sim::Random& rng, Sensor sensor, double size, const std::string& unit) {
  ThermalCalibration t;
  t.sensor = sensor;
  t.T_min = rng.uniform(5, 20);
  t.T_max = t.T_min + rng.uniform(20, 50);
  t.T_ref = rng.uniform(t.T_min, t.T_max);  // not the middle: the targets' own references differ
  t.order = 3;
  t.constant_is_bias = sensor == Sensor::gyroscope;
  t.unit = unit;
  t.device_id = 3932170;
  const double half = 0.5 * (t.T_max - t.T_min);
  for (auto& c : t.coefficients) {
    c = {rng.uniform(-size, size)};
    for (int k = 1; k <= 3; ++k) c.push_back(rng.uniform(-size, size) / std::pow(half, k));
  }
  return t;
}

// ArduPilot, AP_InertialSensor_tempcal.cpp, correct_sensor: T and CALTEMP clamped to
// [TMIN, TMAX]; v -= p(T - tmid) - p(CALTEMP - tmid), p(x) = (c1 + (c2 + c3 x) x) x * 1e-6,
// tmid = (TMIN + TMAX) / 2; before the offsets (and scales) of _rotate_and_correct_*.
Eigen::Vector3d ardupilot_thermal(const std::map<std::string, double>& p, const char* what, const std::string& caltemp,
                                  double T, const Eigen::Vector3d& d) {
  const double lo = p.at("INS_TCAL1_TMIN"), hi = p.at("INS_TCAL1_TMAX"), tmid = (lo + hi) / 2;
  const auto poly = [&](double x) {
    Eigen::Vector3d c[3];
    for (int k = 0; k < 3; ++k) c[k] = vec(p, fmt::format("INS_TCAL1_{}{}_", what, k + 1), "");
    return Eigen::Vector3d((c[0] + (c[1] + c[2] * x) * x) * x * 1e-6);
  };
  return d - poly(std::clamp(T, lo, hi) - tmid) + poly(std::clamp(p.at(caltemp), lo, hi) - tmid);
}

// PX4, TemperatureCompensation::calc_thermal_offsets_3D: dT = clamp(T, TMIN, TMAX) - TREF,
// offset = X0 + X1 dT + X2 dT^2 + X3 dT^3, subtracted before CAL_*_OFF (Accelerometer::Correct).
Eigen::Vector3d px4_thermal_offset(const std::map<std::string, double>& p, const std::string& tc, double T) {
  const double dT = std::clamp(T, p.at(tc + "TMIN"), p.at(tc + "TMAX")) - p.at(tc + "TREF");
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  for (int k = 0; k <= 3; ++k) {
    for (int a = 0; a < 3; ++a) offset[a] += p.at(fmt::format("{}X{}_{}", tc, k, a)) * std::pow(dT, k);
  }
  return offset;
}

// The thermal calibration to both autopilots: their formulas reproduce triax's correction,
// with the static calibration at its own temperature, over and beyond the range (clamped).
TEST(ParameterExport, ThermalCalibrationReproducedByBothAutopilots) {
  sim::Random rng(21);
  for (int trial = 0; trial < 10; ++trial) {
    CalibrationFile file;
    // The accelerometer read in g, calibrated in g; the gyroscope in rad/s.
    file[Sensor::accelerometer] = calibration(Sensor::accelerometer, near_identity(rng, 0.03).diagonal().asDiagonal(),
                                              random_vector(rng, 0.05), 1.0, "g", "g");
    file[Sensor::gyroscope] = calibration(Sensor::gyroscope, Eigen::Matrix3d::Identity(), random_vector(rng, 0.02), 0.0,
                                          "input units", "rad/s");
    file[Sensor::accelerometer]->temperature = rng.uniform(10, 40);
    file[Sensor::gyroscope]->temperature = file[Sensor::accelerometer]->temperature;
    file[Sensor::accelerometer]->device_id = 3932170;
    file[Sensor::gyroscope]->device_id = 3932170;
    ThermalCalibration at = thermal(rng, Sensor::accelerometer, 0.01, "g");
    ThermalCalibration gt = thermal(rng, Sensor::gyroscope, 0.005, "rad/s");
    gt.T_min = at.T_min;  // one IMU, one range (ArduPilot's TMIN/TMAX are shared)
    gt.T_max = at.T_max;
    gt.T_ref = std::clamp(gt.T_ref, gt.T_min, gt.T_max);
    file.thermal[Sensor::accelerometer] = at;
    file.thermal[Sensor::gyroscope] = gt;
    const SensorCorrection accel(file, Sensor::accelerometer), gyro(file, Sensor::gyroscope);
    const auto ap = ardupilot_params(exported(file, ExportTarget::ardupilot));
    const auto px = px4_params(exported(file, ExportTarget::px4));
    EXPECT_EQ(px.at("TC_A_ENABLE"), 1);
    EXPECT_EQ(px.at("TC_A0_ID"), 3932170);
    EXPECT_EQ(ap.at("INS_TCAL1_ENABLE"), 1);
    for (int i = 0; i < 100; ++i) {
      const double T = rng.uniform(at.T_min - 5, at.T_max + 5);
      const Eigen::Vector3d x = random_vector(rng, 1.0);  // g
      const Eigen::Vector3d d = x * 9.80665;              // m/s^2
      const Eigen::Vector3d want = accel(x, T) * 9.80665;
      const Eigen::Vector3d scale = vec(ap, "INS_ACCSCAL_", "");
      expect_relative(
          (ardupilot_thermal(ap, "ACC", "INS_ACC1_CALTEMP", T, d) - vec(ap, "INS_ACCOFFS_", "")).cwiseProduct(scale),
          want);
      expect_relative((d - px4_thermal_offset(px, "TC_A0_", T) - vec(px, "CAL_ACC0_", "OFF"))
                          .cwiseProduct(vec(px, "CAL_ACC0_", "SCALE")),
                      want);
      const Eigen::Vector3d w = random_vector(rng, 0.5);
      const Eigen::Vector3d want_w = gyro(w, T);
      expect_relative(ardupilot_thermal(ap, "GYR", "INS_GYR1_CALTEMP", T, w) - vec(ap, "INS_GYROFFS_", ""), want_w);
      expect_relative(w - px4_thermal_offset(px, "TC_G0_", T) - vec(px, "CAL_GYRO0_", "OFF"), want_w);
    }
  }
}

// A thermal calibration alone: ArduPilot keeps its own offsets at their CALTEMP, PX4 takes the
// gyroscope's whole bias in X0; Kalibr and ROS have no place for it and say what that costs.
TEST(ParameterExport, ThermalCalibrationAlone) {
  sim::Random rng(22);
  CalibrationFile file;
  file.thermal[Sensor::gyroscope] = thermal(rng, Sensor::gyroscope, 0.005, "rad/s");
  const ThermalCalibration& t = *file.thermal[Sensor::gyroscope];
  const std::string ap_text = exported(file, ExportTarget::ardupilot);
  const auto ap = ardupilot_params(ap_text);
  EXPECT_EQ(ap.count("INS_GYR1_CALTEMP"), 0u) << ap_text;
  EXPECT_EQ(ap.count("INS_GYROFFS_X"), 0u) << ap_text;
  const auto px = px4_params(exported(file, ExportTarget::px4));
  EXPECT_EQ(px.count("CAL_GYRO0_XOFF"), 0u);
  for (double T : {t.T_min, t.T_ref, t.T_max, t.T_max + 10}) {
    expect_relative(px4_thermal_offset(px, "TC_G0_", T), t.bias(T));
  }
  EXPECT_FALSE(target_sensors(file, ExportTarget::kalibr, {}));  // nothing Kalibr takes
  file[Sensor::gyroscope] = calibration(Sensor::gyroscope, Eigen::Matrix3d::Identity(), random_vector(rng, 0.02), 0.0,
                                        "input units", "rad/s");
  const std::string ros = exported(file, ExportTarget::ros);
  EXPECT_NE(ros.find("the thermal calibration has no place here: leaving it out errs by up to"), std::string::npos)
      << ros;
  // No device id: PX4 could not tell which gyroscope the polynomial is for.
  file.thermal[Sensor::gyroscope]->device_id.reset();
  auto refused = target_sensors(file, ExportTarget::px4, {});
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("TC_G0_ID"), std::string::npos) << refused.error().message;
}

// Kalibr, kalibr_imu_camera_calibration/IccSensors.py (IccScaledMisalignedImu): the accelerometer
// a_meas = M a_i + b, the gyroscope w_meas = M_g C_gyro_i w_i + b_g, with M lower triangular;
// triax's output in Kalibr's frame i is T_i_b's rotation times triax's. With the biases given
// (Kalibr estimates them), any A is held exactly.
TEST(ParameterExport, KalibrHoldsAnyAUpToItsFrame) {
  sim::Random rng(13);
  for (int trial = 0; trial < 20; ++trial) {
    CalibrationFile file;
    file[Sensor::accelerometer] =
        calibration(Sensor::accelerometer, near_identity(rng, 0.05), random_vector(rng, 0.5), 1.0, "g", "m/s^2");
    file[Sensor::gyroscope] =
        calibration(Sensor::gyroscope, near_identity(rng, 0.05), random_vector(rng, 0.02), 0.0, "rad/s", "rad/s");
    const YAML::Node imu = YAML::Load(exported(file, ExportTarget::kalibr))["imu0"];
    ASSERT_EQ(imu["model"].as<std::string>(), "scale-misalignment");
    const auto matrix = [](const YAML::Node& n) {
      Eigen::Matrix3d m;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) m(r, c) = n[r][c].as<double>();
      }
      return m;
    };
    Eigen::Matrix3d R;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R(r, c) = imu["T_i_b"][r][c].as<double>();
    }
    EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0, 1e-7);
    const Eigen::Matrix3d Ma = matrix(imu["accelerometers"]["M"]);
    const Eigen::Matrix3d Mg = matrix(imu["gyroscopes"]["M"]);
    const Eigen::Matrix3d C = matrix(imu["gyroscopes"]["C_gyro_i"]);
    EXPECT_EQ(Ma(0, 1), 0.0);
    EXPECT_EQ(Ma(0, 2), 0.0);
    EXPECT_EQ(Ma(1, 2), 0.0);
    EXPECT_EQ(Mg(0, 1), 0.0);
    EXPECT_NEAR(C.determinant(), 1.0, 1e-7);
    const auto& acc = *file[Sensor::accelerometer];
    const auto& gyro = *file[Sensor::gyroscope];
    for (const auto& x : readings(rng, acc, 1.0, 50)) {
      // Kalibr's a_i from a reading: M^-1 (a_meas - b_a), with b_a = b in m/s^2 (raw unit).
      const Eigen::Vector3d a_i = Ma.inverse() * (x - acc.b);
      expect_relative(a_i, R * (9.80665 * acc.apply(x)));
    }
    for (const auto& w : readings(rng, gyro, 1.0, 50)) {
      const Eigen::Vector3d w_i = (Mg * C).inverse() * (w - gyro.b);
      expect_relative(w_i, R * gyro.apply(w));
    }
  }
}

// imu_calib (dpkoch/imu_calib, AccelCalib::applyCalib): corrected = SM * raw - bias;
// imu_filter_madgwick (imu_tools, ImuFilterRos): mag - mag_bias.
TEST(ParameterExport, RosReproducesWhatItHolds) {
  sim::Random rng(14);
  CalibrationFile file;
  file[Sensor::accelerometer] =
      calibration(Sensor::accelerometer, near_identity(rng, 0.05), random_vector(rng, 0.5), 9.81, "m/s^2", "m/s^2");
  file[Sensor::magnetometer] =
      calibration(Sensor::magnetometer, Eigen::Matrix3d::Identity(), random_vector(rng, 20), 48, "input units", "uT");
  const YAML::Node y = YAML::Load(exported(file, ExportTarget::ros));
  Eigen::Matrix3d SM;
  for (int k = 0; k < 9; ++k) SM(k / 3, k % 3) = y["SM"][k].as<double>();
  const Eigen::Vector3d bias(y["bias"][0].as<double>(), y["bias"][1].as<double>(), y["bias"][2].as<double>());
  for (const auto& x : readings(rng, *file[Sensor::accelerometer], 9.81)) {
    expect_relative(SM * x - bias, file[Sensor::accelerometer]->apply(x));
  }
  const Eigen::Vector3d mag_bias(y["mag_bias_x"].as<double>(), y["mag_bias_y"].as<double>(),
                                 y["mag_bias_z"].as<double>());
  for (const auto& x : readings(rng, *file[Sensor::magnetometer], 48)) {
    expect_relative(x * 1e-6 - mag_bias, file[Sensor::magnetometer]->apply(x) * 1e-6);
  }
  // Nine significant digits.
  EXPECT_NEAR(y["triax"]["accelerometer"]["A"][1][2].as<double>(), file[Sensor::accelerometer]->A(1, 2), 1e-11);
}

// What a target drops is named and its error computed: over all orientations the RMS equals
// the mean over many directions; on samples, their RMS.
TEST(ParameterExport, DroppedTermsAreNamedWithTheirError) {
  sim::Random rng(15);
  CalibrationFile file;
  file[Sensor::accelerometer] =
      calibration(Sensor::accelerometer, near_identity(rng, 0.02), random_vector(rng, 0.3), 1.0, "g", "m/s^2");
  file[Sensor::gyroscope] =
      calibration(Sensor::gyroscope, near_identity(rng, 0.02), random_vector(rng, 0.01), 0.0, "rad/s", "rad/s");
  Calibration mag =
      calibration(Sensor::magnetometer, near_identity(rng, 0.05), random_vector(rng, 0.2), 0.5, "input units", "gauss");
  mag.options["dip_deg"] = "60";  // aligned to the accelerometer: its rotation is a fact
  file[Sensor::magnetometer] = mag;
  auto sensors = target_sensors(file, ExportTarget::px4, {});
  ASSERT_TRUE(sensors) << sensors.error().message;
  ASSERT_EQ(sensors->size(), 3u);
  for (const TargetSensor& s : *sensors) {
    ASSERT_EQ(s.dropped.size(), 1u) << to_string(s.sensor);
    const auto& cal = *file[s.sensor];
    const double R = s.sensor == Sensor::gyroscope ? 1.0 : s.magnitude;
    RecordingError on_samples(s);
    Eigen::Matrix3Xd raw(3, 20000);
    double sum = 0;
    for (Eigen::Index i = 0; i < raw.cols(); ++i) {
      Eigen::Vector3d y(rng.normal(), rng.normal(), rng.normal());
      // Raw readings of the calibration's own model at |y| = R in the target's units.
      const Eigen::Vector3d d = s.A.inverse() * (R * y.normalized()) + s.b;
      raw.col(i) = d / s.raw_to_unit;
      sum += s.error(d).squaredNorm();
    }
    on_samples.add(raw);
    const DroppedError measured = on_samples.result("samples");
    EXPECT_NEAR(measured.rms, std::sqrt(sum / 20000), 1e-12 * measured.rms);
    // 20000 directions give the mean square within a few percent.
    EXPECT_NEAR(error_over_orientations(s).rms, measured.rms, 0.05 * measured.rms) << to_string(s.sensor);
    EXPECT_GT(measured.rms, 0);
    (void)cal;
  }
  EXPECT_NE((*sensors)[2].dropped[0].find("rotation of A into the accelerometer's frame"), std::string::npos);
}

TEST(ParameterExport, RefusalsSayWhy) {
  CalibrationFile file;
  file[Sensor::accelerometer] = calibration(Sensor::accelerometer, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(),
                                            9.80665, "m/s^2", "m/s^2");
  auto zero = target_sensors(file, ExportTarget::ardupilot, {});
  ASSERT_FALSE(zero);
  EXPECT_NE(zero.error().message.find("exactly zero"), std::string::npos) << zero.error().message;
  file[Sensor::accelerometer]->b = Eigen::Vector3d(0.1, 0, 0);
  file[Sensor::accelerometer]->input_unit.clear();
  auto unit = target_sensors(file, ExportTarget::px4, {});
  ASSERT_FALSE(unit);
  EXPECT_TRUE(test::mentions(unit.error(), "ExportOptions::raw_units[accelerometer]")) << unit.error().message;
  ExportOptions options;
  options.raw_units[Sensor::accelerometer] = "furlongs";
  auto unknown = target_sensors(file, ExportTarget::px4, options);
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().code, ErrorCode::invalid_option);
  EXPECT_EQ(unknown.error().field, "ExportOptions::raw_units[accelerometer]");
  EXPECT_EQ(unknown.error().value, "furlongs");
  EXPECT_EQ(unknown.error().limit.rfind("one of ", 0), 0u) << unknown.error().message;
  options.raw_units[Sensor::accelerometer] = "m/s^2";
  options.instance = 3;
  auto slot = target_sensors(file, ExportTarget::ardupilot, options);
  ASSERT_FALSE(slot);
  EXPECT_EQ(slot.error().field, "ExportOptions::instance");
  EXPECT_EQ(slot.error().value, "3");
  EXPECT_EQ(slot.error().limit, "ArduPilot has sensor slots 0, 1 and 2");
}

TEST(ParameterExport, OptionsOutOfRangeAreRefusedByValidate) {
  EXPECT_TRUE(ExportOptions{}.validate());
  ExportOptions o;
  o.update_rate_hz = -200;
  EXPECT_EQ(o.validate().error().message, "update rate -200 Hz: expected a rate > 0 (0: not known)");
  o = {};
  o.rostopic = "imu0";
  EXPECT_EQ(o.validate().error().message, "rostopic \"imu0\": expected a ROS topic name, /like/this");
  CalibrationFile file;
  file[Sensor::gyroscope] = Calibration{};
  EXPECT_FALSE(target_sensors(file, ExportTarget::kalibr, o));
}

}  // namespace
}  // namespace triax::io
