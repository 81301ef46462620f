#include "triax/io/ulog.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>

#include "io/px4_calibration.hpp"
#include "log_test_helpers.hpp"
#include "test_helpers.hpp"
#include "triax/io/log_file.hpp"
#include "triax/sim/random.hpp"

namespace triax::io {
namespace {

using test::kLogs;

const LogStream& stream(const LogContents& c, const std::string& name) { return log_test::stream_named(c, name); }

using log_test::Means;
using log_test::read_means;

void expect_mean(const Eigen::Vector3d& got, double x, double y, double z) {
  // The README prints 6 decimals.
  EXPECT_NEAR(got.x(), x, 6e-7);
  EXPECT_NEAR(got.y(), y, 6e-7);
  EXPECT_NEAR(got.z(), z, 6e-7);
}

// The facts of ../shared/data/logs/README.md: counts, stamps (µs), means, device ids.
TEST(Ulog, SampleLogSmallHasTheFactsOfItsReadme) {
  const std::string path = kLogs + "sample_log_small.ulg";
  ASSERT_TRUE(is_ulog(path));
  auto c = inspect_ulog(path);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_EQ(c->format, "ULog v1");
  EXPECT_EQ(c->streams.size(), 11u);
  const LogStream& combined = stream(*c, "sensor_combined[0]");
  EXPECT_EQ(combined.count, 1298u);
  EXPECT_EQ(combined.first_ns, 20'326'716'000);
  EXPECT_EQ(combined.last_ns, 26'822'868'000);
  EXPECT_NEAR(combined.rate_hz, 204.6, 0.1);
  const Means m = read_means(path, combined);
  EXPECT_EQ(m.rows, 1298u);
  EXPECT_EQ(m.first_ns, combined.first_ns);
  expect_mean(m.mean[Sensor::accelerometer], -0.017123, -0.166935, -9.621495);
  expect_mean(m.mean[Sensor::gyroscope], 0.004458, 0.000312, 0.001010);

  const LogStream& accel = stream(*c, "sensor_accel[0]");
  EXPECT_EQ(accel.count, 6u);
  EXPECT_EQ(accel.device_id, 2424842u);
  const Means a = read_means(path, accel);
  expect_mean(a.mean[Sensor::accelerometer], 0.678418, 0.263326, -9.752327);
  EXPECT_NEAR(a.temperature, 40.1931, 1e-4);
  EXPECT_EQ(stream(*c, "sensor_accel[1]").device_id, 3670050u);
  expect_mean(read_means(path, stream(*c, "sensor_gyro[2]")).mean[Sensor::gyroscope], -0.006827, -0.019316, -0.002458);
  expect_mean(read_means(path, stream(*c, "sensor_mag[1]")).mean[Sensor::magnetometer], 0.429426, -0.117675, -0.057350);
  EXPECT_EQ(stream(*c, "sensor_mag[2]").count, 0u);  // subscribed, never written

  const LogStream& vm = stream(*c, "vehicle_magnetometer[0]");
  EXPECT_EQ(vm.count, 319u);
  EXPECT_EQ(vm.first_ns, 20'310'847'000);
  EXPECT_EQ(vm.last_ns, 26'810'846'000);
  expect_mean(read_means(path, vm).mean[Sensor::magnetometer], 0.430329, -0.117659, -0.058629);

  ASSERT_EQ(c->warnings.size(), 1u);
  EXPECT_NE(c->warnings[0].find("dropped data once (30 ms in all)"), std::string::npos) << c->warnings[0];
  bool found = false;
  for (const LogParameter& p : c->parameters) {
    if (p.name == "CAL_ACC0_ID") found = true;
  }
  EXPECT_TRUE(found);
  EXPECT_EQ(c->parameters.size(), 980u);
}

// A later PX4: the structs change (timestamp_sample in vehicle_magnetometer), the names do not.
TEST(Ulog, RobologsLayoutsAreBuiltFromTheLogsFormats) {
  const std::string path = kLogs + "robologs_test.ulg";
  auto c = inspect_ulog(path);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_TRUE(c->warnings.empty());
  const LogStream& combined = stream(*c, "sensor_combined[0]");
  EXPECT_EQ(combined.count, 1737u);
  EXPECT_EQ(combined.first_ns, 3'271'491'000);
  EXPECT_EQ(combined.last_ns, 12'208'525'000);
  const Means m = read_means(path, combined);
  expect_mean(m.mean[Sensor::accelerometer], -0.456585, 0.204385, -9.746838);
  expect_mean(m.mean[Sensor::gyroscope], -0.045783, 0.001245, -0.069258);
  EXPECT_EQ(stream(*c, "sensor_gyro[1]").device_id, 4325386u);
  expect_mean(read_means(path, stream(*c, "sensor_accel[1]")).mean[Sensor::accelerometer], -0.388180, 0.397118,
              -7.593769);
  const LogStream& vm1 = stream(*c, "vehicle_magnetometer[1]");
  EXPECT_EQ(vm1.count, 19u);
  EXPECT_EQ(vm1.device_id, 396809u);
  // Given back raw (v1.12): PX4's correction applied again gives the README's logged mean.
  std::string why;
  const auto correction = detail::px4_mag_correction(
      [&](const std::string& name) -> std::optional<double> {
        for (const auto& p : c->parameters) {
          if (p.name == name) return p.value;
        }
        return std::nullopt;
      },
      vm1.device_id, &why);
  ASSERT_TRUE(correction) << why;
  const Eigen::Vector3d raw_mean = read_means(path, vm1).mean[Sensor::magnetometer];
  const Eigen::Vector3d logged = correction->rotation * (correction->scale * (raw_mean - correction->offset));
  EXPECT_LT((logged - Eigen::Vector3d(-0.098088, 0.295121, 0.377304)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(c->parameters.size(), 867u);
}

bool has_warning(const LogContents& c, const std::string& text) {
  for (const auto& w : c.warnings) {
    if (w.find(text) != std::string::npos) return true;
  }
  return false;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A log cut short by a crash is the normal case: everything before the cut is read, and the
// warning gives the offset of the message it ends in.
TEST(Ulog, ALogCutShortIsReadUpToTheCut) {
  test::TempDir dir;
  const std::string full = bytes_of(kLogs + "sample_log_small.ulg");
  auto whole = inspect_ulog(kLogs + "sample_log_small.ulg");
  ASSERT_TRUE(whole);
  const std::size_t all = stream(*whole, "sensor_combined[0]").count;
  std::size_t before = 0;
  for (double share : {0.3, 0.6, 0.9}) {
    const auto cut = static_cast<std::size_t>(share * static_cast<double>(full.size())) + 1;
    const std::string path = dir.write("cut.ulg", full.substr(0, cut));
    auto c = inspect_ulog(path);
    ASSERT_TRUE(c) << c.error().message;
    const std::size_t n = stream(*c, "sensor_combined[0]").count;
    EXPECT_GT(n, before);
    EXPECT_LT(n, all);
    before = n;
    EXPECT_TRUE(has_warning(*c, path + ":")) << share;
    EXPECT_TRUE(has_warning(*c, "the log ends within a message")) << share;
    EXPECT_EQ(read_means(path, stream(*c, "sensor_combined[0]")).rows, n);
  }
}

// Damage inside the log: the reader skips to the next sync marker and goes on.
TEST(Ulog, DamageIsSkippedToTheNextSyncMarker) {
  test::TempDir dir;
  std::string bytes = bytes_of(kLogs + "sample_log_small.ulg");
  const std::size_t at = bytes.size() / 2;
  for (std::size_t i = 0; i < 200; ++i) bytes[at + i] = static_cast<char>(0xEE);
  const std::string path = dir.write("damaged.ulg", bytes);
  auto c = inspect_ulog(path);
  ASSERT_TRUE(c) << c.error().message;
  const std::size_t n = stream(*c, "sensor_combined[0]").count;
  EXPECT_GT(n, 1000u);
  EXPECT_LT(n, 1298u);
  EXPECT_TRUE(has_warning(*c, "to the next sync marker"));
}

TEST(Ulog, NotAULogOrANewerOneIsRefused) {
  test::TempDir dir;
  EXPECT_FALSE(is_ulog(dir.write("a.csv", "t,x,y,z\n")));
  auto none = inspect_ulog(dir.file("missing.ulg"));
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message.find("cannot open"), std::string::npos);
  // Flag bits with an incompatible bit beyond "data appended".
  std::string log = "ULog\x01\x12\x35\x01" + std::string(8, '\0');
  std::string flags(40, '\0');
  flags[8] = 0x02;
  log += std::string("\x28\x00", 2) + "B" + flags;
  auto newer = inspect_ulog(dir.write("newer.ulg", log));
  ASSERT_FALSE(newer);
  EXPECT_NE(newer.error().message.find(":16: incompatible flag bits 0x02"), std::string::npos) << newer.error().message;
}

// Through load_recording, as every command reads a file: the fastest stream with what is needed.
TEST(Ulog, LoadRecordingChoosesTheFastestStreamHoldingWhatIsNeeded) {
  LoadOptions o;
  o.required = {Sensor::magnetometer};
  std::vector<std::string> warnings;
  o.warning = [&](const std::string& w) { warnings.push_back(w); };
  auto mag = load_recording(kLogs + "sample_log_small.ulg", o);
  ASSERT_TRUE(mag) << mag.error().message;
  EXPECT_EQ(mag->size(), 319u);  // vehicle_magnetometer at 50 Hz, not sensor_mag at 1 Hz
  EXPECT_NEAR(mag->rate_hz, 50.0, 0.01);
  EXPECT_EQ(warnings.size(), 1u);
  o.required = {Sensor::accelerometer};
  o.stream = "sensor_accel";
  o.instance = 2;
  auto accel = load_recording(kLogs + "sample_log_small.ulg", o);
  ASSERT_TRUE(accel) << accel.error().message;
  EXPECT_EQ(accel->size(), 6u);
  EXPECT_EQ(accel->temperature.size(), 6u);
  o.stream = "sensor_accel[3]";
  o.instance = -1;
  auto missing = load_recording(kLogs + "sample_log_small.ulg", o);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("no stream sensor_accel[3]; the log has: sensor_accel[0] (accelerometer, 6 "
                                         "samples)"),
            std::string::npos)
      << missing.error().message;
  o.stream = "sensor_gyro[0]";
  auto wrong = load_recording(kLogs + "sample_log_small.ulg", o);
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().message.find("stream sensor_gyro[0] holds the gyroscope, not the accelerometer"),
            std::string::npos)
      << wrong.error().message;
}

// A ULog written by hand: header, then messages of (type, body).
class UlogBytes {
 public:
  UlogBytes() { bytes_ = std::string("ULog\x01\x12\x35\x01", 8) + std::string(8, '\0'); }
  UlogBytes& message(char type, const std::string& body) {
    bytes_ += static_cast<char>(body.size() & 0xFF);
    bytes_ += static_cast<char>(body.size() >> 8);
    bytes_ += type;
    bytes_ += body;
    return *this;
  }
  template <class T>
  static std::string raw(T v) {
    return std::string(reinterpret_cast<const char*>(&v), sizeof v);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

// Found by fuzzing: a device id in a field of another type (here uint64, beyond 32 bits) was
// converted to 32 bits regardless. Only a 32-bit unsigned field is an id.
TEST(Ulog, ADeviceIdOfAnotherTypeIsNotAnId) {
  test::TempDir dir;
  UlogBytes log;
  log.message('F', "sensor_mag:uint64_t timestamp;uint64_t device_id;float x;float y;float z;")
      .message('A', std::string("\x00\x00\x00", 3) + "sensor_mag");
  for (std::uint64_t i = 1; i <= 3; ++i) {
    log.message('D', std::string(2, '\0') + UlogBytes::raw<std::uint64_t>(1000 * i) +
                         UlogBytes::raw<std::uint64_t>(4489190000000000000ull) + UlogBytes::raw(0.1f) +
                         UlogBytes::raw(0.2f) + UlogBytes::raw(0.3f));
  }
  auto c = inspect_ulog(dir.write("id.ulg", log.bytes()));
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_EQ(c->streams.size(), 1u);
  EXPECT_EQ(c->streams[0].count, 3u);
  EXPECT_FALSE(c->streams[0].device_id.has_value());
}

// Found by fuzzing: a format defined again after a subscription to it freed the fields the
// subscription read (use after free). The subscription keeps the layout it was made with.
TEST(Ulog, AFormatDefinedAgainLeavesTheSubscriptionsLayout) {
  test::TempDir dir;
  UlogBytes log;
  log.message('F', "sensor_gyro:uint64_t timestamp;float x;float y;float z;")
      .message('A', std::string("\x00\x00\x00", 3) + "sensor_gyro")
      .message('F', "sensor_gyro:uint8_t a;");
  for (std::uint64_t i = 1; i <= 4; ++i) {
    log.message('D', std::string(2, '\0') + UlogBytes::raw<std::uint64_t>(1000 * i) + UlogBytes::raw(0.5f) +
                         UlogBytes::raw(-0.25f) + UlogBytes::raw(2.0f));
  }
  const std::string path = dir.write("again.ulg", log.bytes());
  auto c = inspect_ulog(path);
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_EQ(c->streams.size(), 1u);
  EXPECT_EQ(c->streams[0].count, 4u);
  const Means m = read_means(path, c->streams[0]);
  expect_mean(m.mean[Sensor::gyroscope], 0.5, -0.25, 2.0);
}

}  // namespace
}  // namespace triax::io

namespace triax::io {
namespace {

// calibrate imu takes a log's magnetometer from the stream beside the IMU's: calibrated by PX4
// as the IMU stream is, or raw with raw. v1.11 (sample_log_small): sensor_combined with
// vehicle_magnetometer, and no raw magnetometer (the drivers calibrate it); v1.12 (robologs):
// sensor_accel with vehicle_magnetometer given back raw (2 Hz, where sensor_mag is 1 Hz), and no
// calibrated one for sensor_combined.
TEST(Ulog, TheMagnetometerBesideAnImuStreamIsCalibratedAsItIs) {
  const auto beside = [](const std::string& log, const std::string& imu) -> std::string {
    auto c = inspect_ulog(std::string(TRIAX_TEST_DATA) + "/logs/" + log);
    EXPECT_TRUE(c) << c.error().message;
    if (!c) return "";
    for (const LogStream& s : c->streams) {
      if (s.name == imu) {
        const LogStream* m = magnetometer_beside(*c, s);
        return m ? m->name : "none";
      }
    }
    return "no " + imu;
  };
  EXPECT_EQ(beside("sample_log_small.ulg", "sensor_combined[0]"), "vehicle_magnetometer[0]");
  EXPECT_EQ(beside("sample_log_small.ulg", "sensor_accel[0]"), "none");
  EXPECT_EQ(beside("robologs_test.ulg", "sensor_accel[0]").rfind("vehicle_magnetometer[", 0), 0u);
  EXPECT_EQ(beside("robologs_test.ulg", "sensor_combined[0]"), "none");
}

}  // namespace
}  // namespace triax::io

namespace triax::io {
namespace {

using log_test::stream_named;

// ver_sw_release: v1.12.3, the release from which vehicle_magnetometer is given back raw.
std::string release_message() {
  const std::string key = "uint32_t ver_sw_release";
  return std::string(1, static_cast<char>(key.size())) + key + UlogBytes::raw<std::uint32_t>(0x010C0300);
}

std::string parameter_message(const std::string& type, const std::string& name, float value) {
  const std::string key = type + " " + name;
  std::string body = std::string(1, static_cast<char>(key.size())) + key;
  if (type == "float") return body + UlogBytes::raw(value);
  return body + UlogBytes::raw(static_cast<std::int32_t>(value));
}

// PX4's Magnetometer::Correct (src/lib/sensor_calibration/Magnetometer.hpp) applied to raw d:
// R (S (d - offset)); vehicle_magnetometer read back gives d again.
TEST(Ulog, VehicleMagnetometerIsGivenBackRawWithTheLogsCalibration) {
  test::TempDir dir;
  const Eigen::Vector3d offset(0.12, -0.31, 0.05), diag(0.97, 1.03, 1.01), off(0.02, -0.015, 0.01);
  Eigen::Matrix3d S;
  S << diag[0], off[0], off[1], off[0], diag[1], off[2], off[1], off[2], diag[2];
  for (const int rot : {-1, 8}) {  // internal (the board's yaw 180), external (roll 180)
    UlogBytes log;
    log.message('I', release_message());
    const auto p = [&](const std::string& type, const std::string& name, double v) {
      log.message('P', parameter_message(type, name, static_cast<float>(v)));
    };
    p("int32_t", "CAL_MAG0_ID", 1000);
    p("int32_t", "CAL_MAG1_ID", 396825);
    p("int32_t", "CAL_MAG1_ROT", rot);
    p("int32_t", "SENS_BOARD_ROT", 4);
    p("float", "SENS_BOARD_X_OFF", 1.5);
    p("float", "SENS_BOARD_Y_OFF", -2.0);
    for (int a = 0; a < 3; ++a) {
      const std::string axis(1, "XYZ"[a]);
      p("float", "CAL_MAG1_" + axis + "OFF", offset[a]);
      p("float", "CAL_MAG1_" + axis + "SCALE", diag[a]);
      p("float", "CAL_MAG1_" + axis + "ODIAG", off[a]);
    }
    log.message('F',
                "vehicle_magnetometer:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;"
                "float[3] magnetometer_ga;")
        .message('A', std::string("\x00\x00\x00", 3) + "vehicle_magnetometer");
    // The parameters as float32, as the log holds them.
    const auto f = [](const Eigen::Vector3d& v) { return v.cast<float>().cast<double>(); };
    Eigen::Matrix3d Sf = S.cast<float>().cast<double>();
    const Eigen::Matrix3d board = *detail::px4_rotation(rot >= 0 ? rot : 4);
    const double k = M_PI / 180;
    const Eigen::Matrix3d level = (Eigen::AngleAxisd(0, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(static_cast<float>(-2.0) * k, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(static_cast<float>(1.5) * k, Eigen::Vector3d::UnitX()))
                                      .toRotationMatrix();
    sim::Random rng(21);
    std::vector<Eigen::Vector3d> raws;
    for (int i = 1; i <= 30; ++i) {
      const Eigen::Vector3d d(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6));
      const Eigen::Vector3d y = level * board * (Sf * (d - f(offset)));
      std::string body = std::string(2, '\0') + UlogBytes::raw<std::uint64_t>(20000 * i) +
                         UlogBytes::raw<std::uint64_t>(20000 * i) + UlogBytes::raw<std::uint32_t>(396825);
      for (int a = 0; a < 3; ++a) body += UlogBytes::raw(static_cast<float>(y[a]));
      log.message('D', body);
      raws.push_back(d);
    }
    const std::string path = dir.write("mag.ulg", log.bytes());
    auto c = inspect_ulog(path);
    ASSERT_TRUE(c) << c.error().message;
    const LogStream& s = stream_named(*c, "vehicle_magnetometer[0]");
    EXPECT_EQ(s.note.rfind("logged calibrated by PX4; given back raw with the log's CAL_MAG1_*", 0), 0u) << s.note;
    std::size_t row = 0;
    ASSERT_TRUE(read_ulog(path, s, [&](const LogBlock& b) {
      for (Eigen::Index i = 0; i < b.sensors[Sensor::magnetometer]->cols(); ++i, ++row) {
        // float32 values of about 1 gauss: 1e-6 gauss.
        EXPECT_LT((b.sensors[Sensor::magnetometer]->col(i) - raws[row]).norm(), 1e-6) << rot << " " << row;
      }
    }));
    EXPECT_EQ(row, 30u);
  }
}

// A device no slot holds stays calibrated, and its note says why.
TEST(Ulog, AMagnetometerWithoutItsSlotStaysCalibrated) {
  test::TempDir dir;
  UlogBytes log;
  log.message('I', release_message());
  log.message('P', parameter_message("int32_t", "CAL_MAG0_ID", 5));
  log.message('F', "vehicle_magnetometer:uint64_t timestamp;uint32_t device_id;float[3] magnetometer_ga;")
      .message('A', std::string("\x00\x00\x00", 3) + "vehicle_magnetometer");
  for (int i = 1; i <= 3; ++i) {
    log.message('D', std::string(2, '\0') + UlogBytes::raw<std::uint64_t>(1000 * i) + UlogBytes::raw<std::uint32_t>(7) +
                         UlogBytes::raw(0.1f) + UlogBytes::raw(0.2f) + UlogBytes::raw(0.3f));
  }
  auto c = inspect_ulog(dir.write("mag.ulg", log.bytes()));
  ASSERT_TRUE(c) << c.error().message;
  const LogStream& s = stream_named(*c, "vehicle_magnetometer[0]");
  EXPECT_EQ(s.note.rfind("calibrated by PX4", 0), 0u) << s.note;
  EXPECT_NE(s.note.find("not undone: no CAL_MAGn_ID holds device 7"), std::string::npos) << s.note;
}

}  // namespace
}  // namespace triax::io
