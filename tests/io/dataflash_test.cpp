#include "triax/io/dataflash.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstring>

#include "log_test_helpers.hpp"
#include "test_helpers.hpp"
#include "triax/io/log_file.hpp"

namespace triax::io {
namespace {

const std::string kLog = std::string(TRIAX_TEST_DATA) + "/logs/backend_log_80k.bin";

const LogStream& stream(const LogContents& c, const std::string& name) { return log_test::stream_named(c, name); }

double parameter(const LogContents& c, const std::string& name) {
  for (const LogParameter& p : c.parameters) {
    if (p.name == name) return p.value;
  }
  ADD_FAILURE() << "no parameter " << name;
  return 0;
}

using log_test::Means;
using log_test::read_means;

// AP_Compass_Backend::correct_field (ArduPilot master, libraries/AP_Compass/AP_Compass_Backend.cpp):
// mag += offsets; mag *= scale_factor (when in 1/1.5..1.5); mag = M * mag; mag += motor_offset.
Eigen::Vector3d correct_field(Eigen::Vector3d raw, const Eigen::Vector3d& ofs, const Eigen::Vector3d& dia,
                              const Eigen::Vector3d& odi, double scale, const Eigen::Vector3d& motor) {
  raw += ofs;
  if (scale >= 1.0 / 1.5 && scale <= 1.5) raw *= scale;
  Eigen::Matrix3d M;
  M << dia.x(), odi.x(), odi.y(), odi.x(), dia.y(), odi.z(), odi.y(), odi.z(), dia.z();
  return M * raw + motor;
}

// The facts of ../shared/data/logs/README.md, and MAG given back raw with the log's parameters.
TEST(Dataflash, BackendLogHasTheFactsOfItsReadme) {
  ASSERT_TRUE(is_dataflash(kLog));
  auto c = inspect_dataflash(kLog);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->parameters.size(), 1077u);
  ASSERT_FALSE(c->description.empty());
  EXPECT_EQ(c->description[0], "ArduCopter V4.6.2 (1ebd4d99)");
  // 80 KiB of a longer log: the last 2 bytes are the start of a message.
  ASSERT_EQ(c->warnings.size(), 1u);
  EXPECT_NE(c->warnings[0].find(":81918: the log ends within a message header (2 bytes left)"), std::string::npos)
      << c->warnings[0];
  const LogStream& imu0 = stream(*c, "IMU[0]");
  EXPECT_EQ(imu0.count, 10u);
  EXPECT_EQ(imu0.first_ns, 140'209'868'000);
  EXPECT_EQ(imu0.last_ns, 140'575'610'000);
  EXPECT_TRUE(imu0.temperature);
  const Means m0 = read_means(kLog, imu0);
  EXPECT_NEAR(m0.mean[Sensor::accelerometer].x(), 0.603044, 6e-7);
  EXPECT_NEAR(m0.mean[Sensor::accelerometer].y(), 0.868615, 6e-7);
  EXPECT_NEAR(m0.mean[Sensor::accelerometer].z(), -9.759360, 6e-7);
  EXPECT_NEAR(m0.mean[Sensor::gyroscope].x(), 0.004689, 6e-7);
  EXPECT_NEAR(m0.mean[Sensor::gyroscope].z(), -0.000334, 6e-7);
  EXPECT_NEAR(m0.temperature, 37.308687, 6e-7);
  EXPECT_NEAR(read_means(kLog, stream(*c, "IMU[1]")).mean[Sensor::accelerometer].y(), 0.915751, 6e-7);

  // MAG logs M (s (raw + OFS)) + motor (here MO = 0): its mean, from the README, taken back.
  for (int i : {0, 1}) {
    const LogStream& mag = stream(*c, "MAG[" + std::to_string(i) + "]");
    EXPECT_EQ(mag.count, 4u);
    EXPECT_EQ(mag.first_ns, 140'286'214'000);
    EXPECT_EQ(mag.units[Sensor::magnetometer], "mGauss");
    const std::string n = i == 0 ? "" : "2";
    Eigen::Vector3d ofs, dia, odi;
    for (int a = 0; a < 3; ++a) {
      const std::string axis(1, "XYZ"[a]);
      ofs[a] = parameter(*c, "COMPASS_OFS" + n + "_" + axis);
      dia[a] = parameter(*c, "COMPASS_DIA" + n + "_" + axis);
      odi[a] = parameter(*c, "COMPASS_ODI" + n + "_" + axis);
    }
    const Eigen::Vector3d logged =
        i == 0 ? Eigen::Vector3d(-47.75, -234.75, 453.75) : Eigen::Vector3d(-71.5, -225.75, 446.75);
    const Eigen::Vector3d raw = read_means(kLog, mag).mean[Sensor::magnetometer];
    EXPECT_LT((correct_field(raw, ofs, dia, odi, 0.0, Eigen::Vector3d::Zero()) - logged).norm(), 1e-9) << i;
  }
  EXPECT_NEAR(parameter(*c, "COMPASS_DIA2_X"), 1.0230, 1e-4);
}

// A DataFlash log written by hand: FMT messages, then messages of a defined type.
class DataflashBytes {
 public:
  DataflashBytes& format(std::uint8_t type, std::uint8_t length, const std::string& name, const std::string& types,
                         const std::string& columns) {
    std::string m("\xA3\x95\x80", 3);
    m += static_cast<char>(type);
    m += static_cast<char>(length);
    m += padded(name, 4) + padded(types, 16) + padded(columns, 64);
    bytes_ += m;
    return *this;
  }
  DataflashBytes& message(std::uint8_t type, const std::string& payload) {
    bytes_ += std::string("\xA3\x95", 2) + static_cast<char>(type) + payload;
    return *this;
  }
  template <class T>
  static std::string raw(T v) {
    return std::string(reinterpret_cast<const char*>(&v), sizeof v);
  }
  static std::string padded(const std::string& s, std::size_t n) { return s + std::string(n - s.size(), '\0'); }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// The round trip ArduPilot makes: raw fields through correct_field with a soft-iron matrix,
// a scale and a motor offset, logged as whole milligauss; the reader gives the raw field
// back to within what the rounding leaves. Parameters changed mid-log apply from then on.
TEST(Dataflash, MagIsGivenBackRawWithTheParametersOfItsTime) {
  test::TempDir dir;
  DataflashBytes log;
  log.format(32, 35, "PARM", "QNff", "TimeUS,Name,Value,Default")
      .format(113, 35, "MAG", "QBhhhhhhhhhBI", "TimeUS,I,MagX,MagY,MagZ,OfsX,OfsY,OfsZ,MOX,MOY,MOZ,Health,S");
  const auto parm = [&](const std::string& name, float value) {
    log.message(32, DataflashBytes::raw<std::uint64_t>(1) + DataflashBytes::padded(name, 16) +
                        DataflashBytes::raw(value) + DataflashBytes::raw(0.0f));
  };
  Eigen::Vector3d ofs(-120.5, 33.25, 80.0), dia(1.05, 0.97, 1.02), odi(0.03, -0.02, 0.01);
  const double scale = 1.1;
  const char* axes[3] = {"X", "Y", "Z"};
  const auto set_all = [&] {
    for (int a = 0; a < 3; ++a) {
      parm(std::string("COMPASS_OFS2_") + axes[a], static_cast<float>(ofs[a]));
      parm(std::string("COMPASS_DIA2_") + axes[a], static_cast<float>(dia[a]));
      parm(std::string("COMPASS_ODI2_") + axes[a], static_cast<float>(odi[a]));
    }
    parm("COMPASS_SCALE2", static_cast<float>(scale));
  };
  set_all();
  sim::Random rng(9);
  std::vector<Eigen::Vector3d> raws;
  for (int k = 0; k < 40; ++k) {
    if (k == 20) {  // a new calibration mid-log
      ofs = Eigen::Vector3d(10.0, -5.5, 2.0);
      set_all();
    }
    const Eigen::Vector3d raw(rng.uniform(-400, 400), rng.uniform(-400, 400), rng.uniform(-400, 400));
    const Eigen::Vector3d motor(3.0, -2.0, 1.0);
    const Eigen::Vector3d field = correct_field(raw, ofs.cast<float>().cast<double>(), dia.cast<float>().cast<double>(),
                                                odi.cast<float>().cast<double>(), static_cast<float>(scale), motor);
    std::string p = DataflashBytes::raw<std::uint64_t>(1000000 + 100000 * k) + DataflashBytes::raw<std::uint8_t>(1);
    for (int a = 0; a < 3; ++a) p += DataflashBytes::raw(static_cast<std::int16_t>(std::lround(field[a])));
    for (int a = 0; a < 3; ++a) p += DataflashBytes::raw(static_cast<std::int16_t>(std::lround(ofs[a])));
    for (int a = 0; a < 3; ++a) p += DataflashBytes::raw(static_cast<std::int16_t>(motor[a]));
    p += DataflashBytes::raw<std::uint8_t>(1) + DataflashBytes::raw<std::uint32_t>(0);
    log.message(113, p);
    raws.push_back(raw);
  }
  const std::string path = dir.write("mag.bin", log.bytes());
  auto c = inspect_dataflash(path);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_TRUE(c->warnings.empty());
  const LogStream& mag = stream(*c, "MAG[1]");
  ASSERT_EQ(mag.count, 40u);
  std::size_t row = 0;
  // Rounding to whole milligauss moves each axis by 0.5 at most; M^-1 / s grows that by < 1.
  auto s = read_dataflash(path, mag, [&](const LogBlock& b) {
    for (Eigen::Index i = 0; i < b.sensors[Sensor::magnetometer]->cols(); ++i, ++row) {
      EXPECT_LT((b.sensors[Sensor::magnetometer]->col(i) - raws[row]).cwiseAbs().maxCoeff(), 1.0) << row;
    }
  });
  ASSERT_TRUE(s) << s.error().message;
  EXPECT_EQ(row, 40u);
}

// Damage inside the log is passed by scanning for the next header.
// A log of its own: FMT defines ACC (TimeUS, I, AccX-Z), whose instance is a uint64 here.
std::string message(std::uint8_t type, const std::string& payload) {
  return std::string("\xA3\x95") + static_cast<char>(type) + payload;
}
template <class T>
std::string bytes_of(T v) {
  std::string b(sizeof v, '\0');
  std::memcpy(b.data(), &v, sizeof v);
  return b;
}
std::string padded(const std::string& s, std::size_t n) { return s + std::string(n - s.size(), '\0'); }

// A message whose instance is no small whole number (a fuzzed log's 2e18, cast to int, was
// undefined): skipped and counted, the others read.
TEST(Dataflash, AnInstanceThatIsNoSmallNumberIsSkippedAndSaid) {
  test::TempDir dir;
  const std::string fmt_acc = std::string(1, static_cast<char>(200)) + static_cast<char>(3 + 8 + 8 + 12) +
                              padded("ACC", 4) + padded("QQfff", 16) + padded("TimeUS,I,AccX,AccY,AccZ", 64);
  std::string log = message(128, fmt_acc);
  const auto acc = [](std::uint64_t t_us, std::uint64_t instance) {
    return message(200, bytes_of(t_us) + bytes_of(instance) + bytes_of(0.1f) + bytes_of(-0.2f) + bytes_of(9.8f));
  };
  for (std::uint64_t k = 0; k < 4; ++k) log += acc(1000 + 1000 * k, 0);
  log += acc(5000, 2000000000000000000ull);
  log += acc(6000, 256);
  log += acc(7000, 0);
  auto c = inspect_dataflash(dir.write("instances.bin", log));
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_EQ(c->streams.size(), 1u);
  EXPECT_EQ(c->streams[0].name, "ACC[0]");
  EXPECT_EQ(c->streams[0].count, 5u);
  bool said = false;
  for (const auto& w : c->warnings) said = said || w.find("2 ACC messages skipped") != std::string::npos;
  EXPECT_TRUE(said) << (c->warnings.empty() ? std::string("no warning") : c->warnings.front());
}

TEST(Dataflash, DamageIsSkippedToTheNextMessage) {
  test::TempDir dir;
  std::string bytes = test::read_text(kLog);
  for (std::size_t i = 0; i < 50; ++i) bytes[60000 + i] = static_cast<char>(0x11);
  const std::string path = dir.write("damaged.bin", bytes);
  auto c = inspect_dataflash(path);
  ASSERT_TRUE(c) << c.error().message;
  bool skipped = false;
  for (const auto& w : c->warnings) skipped = skipped || w.find("damaged bytes") != std::string::npos;
  EXPECT_TRUE(skipped);
  EXPECT_GE(stream(*c, "IMU[0]").count, 9u);
  EXPECT_FALSE(is_dataflash(dir.write("text.bin", "t,x,y,z\n")));
}

TEST(Dataflash, CommandsChooseTheFastestStream) {
  LoadOptions o;
  o.required = {Sensor::accelerometer, Sensor::gyroscope};
  auto rec = load_recording(kLog, o);
  ASSERT_TRUE(rec) << rec.error().message;
  EXPECT_EQ(rec->size(), 10u);
  EXPECT_EQ(rec->temperature.size(), 10u);
  // The gyroscope alone: the batch sampler's 2 kHz stream.
  o.required = {Sensor::gyroscope};
  o.only_required = true;
  auto gyro = load_recording(kLog, o);
  ASSERT_TRUE(gyro) << gyro.error().message;
  EXPECT_EQ(gyro->size(), 576u);
}

// The units come from FMTU, UNIT and MULT where the log has them: MAG's int16 with Gauss x
// 1e-3 is milligauss; an IMU whose FMTU says g would say so (and export would convert it).
TEST(Dataflash, UnitsAreTheOnesTheLogStates) {
  test::TempDir dir;
  DataflashBytes log;
  log.format(40, 76, "UNIT", "QbZ", "TimeUS,Id,Label")
      .format(41, 20, "MULT", "Qbd", "TimeUS,Id,Mult")
      .format(42, 44, "FMTU", "QBNN", "TimeUS,FmtType,UnitIds,MultIds")
      .format(43, 32, "ACC", "QBQfff", "TimeUS,I,SampleUS,AccX,AccY,AccZ");
  const auto unit = [&](char id, const std::string& label) {
    log.message(40, DataflashBytes::raw<std::uint64_t>(1) + DataflashBytes::raw(static_cast<std::int8_t>(id)) +
                        DataflashBytes::padded(label, 64));
  };
  unit('s', "s");
  unit('#', "instance");
  unit('k', "km/s/s");
  log.message(41, DataflashBytes::raw<std::uint64_t>(1) + DataflashBytes::raw(static_cast<std::int8_t>('C')) +
                      DataflashBytes::raw(1e-3));
  log.message(41, DataflashBytes::raw<std::uint64_t>(1) + DataflashBytes::raw(static_cast<std::int8_t>('-')) +
                      DataflashBytes::raw(0.0));
  log.message(42, DataflashBytes::raw<std::uint64_t>(1) + DataflashBytes::raw<std::uint8_t>(43) +
                      DataflashBytes::padded("s#skkk", 16) + DataflashBytes::padded("C--CCC", 16));
  for (int k = 0; k < 5; ++k) {
    log.message(43, DataflashBytes::raw<std::uint64_t>(1000 * k) + DataflashBytes::raw<std::uint8_t>(0) +
                        DataflashBytes::raw<std::uint64_t>(1000 * k) + DataflashBytes::raw(0.5f) +
                        DataflashBytes::raw(0.25f) + DataflashBytes::raw(9.8f));
  }
  auto c = inspect_dataflash(dir.write("units.bin", log.bytes()));
  ASSERT_TRUE(c) << c.error().message;
  // km/s/s x 1e-3 (a made-up unit: said as it is, with the prefix).
  EXPECT_EQ(stream(*c, "ACC[0]").units[Sensor::accelerometer], "mkm/s/s");
  auto backend = inspect_dataflash(kLog);
  ASSERT_TRUE(backend);
  EXPECT_EQ(stream(*backend, "MAG[0]").units[Sensor::magnetometer], "mGauss");
  EXPECT_EQ(stream(*backend, "IMU[0]").units[Sensor::accelerometer], "m/s^2");
}

// The batch sampler (ISBH/ISBD): the README's 576 of 1024 samples (the log is cut), timed from
// SampleUS at smp_rate, each raw / mul in rad/s.
TEST(Dataflash, BatchSamplerGivesTheSensorsRateStream) {
  auto c = inspect_dataflash(kLog);
  ASSERT_TRUE(c) << c.error().message;
  const LogStream* batch = nullptr;
  for (const LogStream& s : c->streams) {
    if (s.name == "ISB_GYR[0]") batch = &s;
  }
  ASSERT_TRUE(batch);
  EXPECT_EQ(batch->count, 576u);
  EXPECT_EQ(batch->first_ns, 140184099000);
  // The README prints smp_rate to 3 decimals: 575 samples at it are known to 0.0005/2000 of 0.29 s.
  EXPECT_NEAR(static_cast<double>(batch->last_ns), 140184099000 + 575 * 1e9 / 2000.315, 100);
  EXPECT_NEAR(batch->rate_hz, 2000.315, 0.01);
  EXPECT_EQ(batch->sensors, std::vector<Sensor>{Sensor::gyroscope});
  EXPECT_EQ(batch->note.rfind("calibrated by ArduPilot", 0), 0u);
  const auto m = read_means(kLog, *batch);
  EXPECT_NEAR(m.mean[Sensor::gyroscope][0], 0.004281, 6e-7);
  EXPECT_NEAR(m.mean[Sensor::gyroscope][1], -0.002134, 6e-7);
  EXPECT_NEAR(m.mean[Sensor::gyroscope][2], -0.000139, 6e-7);
}

}  // namespace
}  // namespace triax::io
