#include "triax/io/recording.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "test_helpers.hpp"
#include "triax/io/recording_merge.hpp"
#include "triax/io/sensor_stream.hpp"

namespace triax::io {
namespace {

using test::TempDir;

// on_rows hands each row over once, in file order, while the file is still being read on
// two threads (a file of several blocks): the rows it was given are the recording's.
TEST(Recording, OnRowsPassesEveryRowOnceInOrder) {
  TempDir dir;
  std::string text = "t,ax,ay,az,mx,my,mz\n";
  const int rows = 120000;
  for (int i = 0; i < rows; ++i) text += fmt::format("{},{},{}.5,-2,{}.25,{},7\n", 0.01 * i, i, i % 13, i % 101, -i);
  const auto path = dir.write("big.csv", text);
  for (int threads : {1, 2}) {
    LoadOptions options;
    options.threads = threads;
    std::size_t next = 0;
    int calls = 0;
    Eigen::Matrix3Xd given(3, rows);
    options.on_rows = [&](const Recording& partial, std::size_t first, std::size_t n) {
      ASSERT_EQ(first, next) << "rows out of order or passed twice";
      given.middleCols(static_cast<Eigen::Index>(first), static_cast<Eigen::Index>(n)) =
          partial[Sensor::magnetometer].middleCols(static_cast<Eigen::Index>(first), static_cast<Eigen::Index>(n));
      next = first + n;
      ++calls;
    };
    auto rec = load_recording(path, options);
    ASSERT_TRUE(rec) << rec.error().message;
    EXPECT_EQ(next, static_cast<std::size_t>(rows));
    EXPECT_GT(calls, 1) << "a file of several blocks arrives in several";
    EXPECT_EQ(given, (*rec)[Sensor::magnetometer]);
  }
}

// The rows arrive in the same pieces on one thread as on two (the file alone fixes its
// blocks): a calibrator fed with them (calibrate mag's) then gives the same bits on a
// machine of one core as of two. A file of 3 MB: between the sizes read in one block and
// those whose blocks are the largest.
TEST(Recording, OnRowsPiecesAreTheSameOnOneThreadAsOnTwo) {
  TempDir dir;
  std::string text = "t,mx,my,mz\n";
  for (int i = 0; i < 125000; ++i)
    text += fmt::format("{:.2f},{}.125,{}.5,-{}.75\n", 0.01 * i, i % 977, i % 13, i % 101);
  ASSERT_GT(text.size(), 3u << 20);
  const auto path = dir.write("mid.csv", text);
  std::vector<std::pair<std::size_t, std::size_t>> pieces[2];
  for (int threads : {1, 2}) {
    LoadOptions options;
    options.threads = threads;
    options.on_rows = [&](const Recording&, std::size_t first, std::size_t n) {
      pieces[threads - 1].emplace_back(first, n);
    };
    auto rec = load_recording(path, options);
    ASSERT_TRUE(rec) << rec.error().message;
  }
  EXPECT_GT(pieces[0].size(), 1u);
  EXPECT_EQ(pieces[0], pieces[1]);
}

TEST(Recording, FindsColumnsByHeaderNameAnyCase) {
  TempDir dir;
  const auto p = dir.write("r.csv",
                           "Timestamp,Acc_X,ACC_Y,acc_z,Gyro_X [rad/s],gyro_y,gyro_z,mag.x,mag.y,mag.z,temp\n"
                           "0,1,2,3,4,5,6,7,8,9,25\n0.01,1,2,3,4,5,6,7,8,9,25\n");
  auto rec = load_recording(p, {});
  ASSERT_TRUE(rec) << rec.error().message;
  EXPECT_TRUE(rec->has(Sensor::accelerometer));
  EXPECT_TRUE(rec->has(Sensor::gyroscope));
  EXPECT_TRUE(rec->has(Sensor::magnetometer));
  EXPECT_EQ((*rec)[Sensor::gyroscope](0, 1), 4.0);
  EXPECT_EQ((*rec)[Sensor::magnetometer](2, 0), 9.0);
  EXPECT_NEAR(rec->rate_hz, 100.0, 1e-9);
}

TEST(Recording, ReadsATemperatureColumnByNameOrNumber) {
  TempDir dir;
  for (const char* name : {"temp", "Temperature [C]", "temp_c", "IMU_temp", "t_imu"}) {
    const auto p = dir.write("r.csv", fmt::format("t,gx,gy,gz,{}\n0,1,2,3,25.5\n0.01,1,2,3,26\n", name));
    auto rec = load_recording(p, {});
    ASSERT_TRUE(rec) << rec.error().message;
    EXPECT_EQ(rec->temperature, (std::vector<double>{25.5, 26})) << name;
  }
  const auto p = dir.write("r.csv", "t,gx,gy,gz,board\n0,1,2,3,25.5\n0.01,1,2,3,26\n");
  EXPECT_TRUE(load_recording(p, {})->temperature.empty());
  LoadOptions o;
  o.columns = "temp=5";
  EXPECT_EQ(load_recording(p, o)->temperature, (std::vector<double>{25.5, 26}));
  o.columns = "temp=board";
  EXPECT_EQ(load_recording(p, o)->temperature, (std::vector<double>{25.5, 26}));
  o.read_temperature = false;
  EXPECT_TRUE(load_recording(p, o)->temperature.empty());
}

// A temperature logged apart (a ROS Temperature topic) is interpolated onto the sensor's stamps.
TEST(Recording, MergeByTimeInterpolatesATemperatureStream) {
  Recording gyro;
  gyro.path = "gyro";
  gyro.t_ns = {0, 250'000'000, 500'000'000, 750'000'000, 1'000'000'000};
  gyro.sensors[Sensor::gyroscope] = Eigen::Matrix3Xd::Zero(3, 5);
  Recording temperature;
  temperature.path = "temp";
  temperature.t_ns = {0, 1'000'000'000};
  temperature.temperature = {20.0, 24.0};
  auto merged = merge_by_time(gyro, {temperature});
  ASSERT_TRUE(merged) << merged.error().message;
  EXPECT_EQ(merged->temperature, (std::vector<double>{20, 21, 22, 23, 24}));
  // The base's own temperature wins.
  gyro.temperature = {1, 2, 3, 4, 5};
  EXPECT_EQ(merge_by_time(gyro, {temperature})->temperature, gyro.temperature);
}

TEST(Recording, ShortNamesAndExplicitColumns) {
  TempDir dir;
  const auto p = dir.write("r.csv", "idx,a,b,c\n0,1,2,3\n1,4,5,6\n");
  LoadOptions o;
  o.columns = "ax=2,ay=b,az=4";
  o.rate_hz = 50;
  auto rec = load_recording(p, o);
  ASSERT_TRUE(rec) << rec.error().message;
  EXPECT_EQ((*rec)[Sensor::accelerometer](1, 1), 5.0);
  EXPECT_EQ(rec->rate_hz, 50.0);
  LoadOptions bad;
  bad.columns = "ax=2,ay=3";
  // The option at fault, the item of it and what was expected.
  const auto spec_error = [&](std::string_view value, std::string_view limit) {
    const Error e = load_recording(p, bad).error();
    EXPECT_EQ(e.code, ErrorCode::invalid_option) << e.message;
    EXPECT_EQ(e.field, "LoadOptions::columns") << e.message;
    EXPECT_EQ(e.value, value) << e.message;
    EXPECT_EQ(e.limit, limit) << e.message;
    EXPECT_TRUE(test::mentions(e, "LoadOptions::columns", value)) << e.message;
  };
  spec_error("", "give all three of ax, ay, az for the accelerometer");
  bad.columns = "ax=9,ay=3,az=4";
  spec_error("ax=9", "the file has columns 1..4");
  bad.columns = "qx=1";
  EXPECT_NE(load_recording(p, bad).error().message.find("unknown key \"qx\""), std::string::npos);
  // One column for two axes was read as one axis and zeros for the other (the streamed path's
  // second slot never filled): refused.
  bad.columns = "mx=2,my=b,mz=3";
  spec_error("", "my and mz are both column 3: each axis needs its own");
  bad.rate_hz = 50;
  EXPECT_FALSE(stream_sensor(p, Sensor::magnetometer, bad, [](const SampleBlock&) {}));
}

TEST(Recording, OptionsOutOfRangeAreRefused) {
  TempDir dir;
  const auto p = dir.write("r.csv", "mx,my,mz\n1,2,3\n4,5,6\n");
  LoadOptions o;
  o.rate_hz = -1;
  EXPECT_EQ(load_recording(p, o).error().message, "rate -1 Hz: expected a rate > 0 (0: from the time column)");
  o = {};
  o.threads = -2;
  EXPECT_EQ(load_recording(p, o).error().message, "-2 threads: expected >= 0 (0: as the file's size suits)");
  EXPECT_FALSE(stream_sensor(p, Sensor::magnetometer, o, [](const SampleBlock&) {}));
  o = {};
  o.instance = -5;
  EXPECT_FALSE(o.validate());
  EXPECT_TRUE(LoadOptions{}.validate());

  auto format = inspect_text(p);
  ASSERT_TRUE(format);
  ReadOptions r;
  r.columns = {0, 1, 1};
  EXPECT_EQ(read_text_table(*format, r).error().message, "column 1 is asked for twice");
  r.columns = {0, -1};
  EXPECT_FALSE(r.validate());
  r.columns = {0, 1};
  r.increasing_column = 2;
  EXPECT_EQ(r.validate().error().message, "increasing column 2: expected one of the columns read (or -1 for none)");
  r.increasing_column = 0;
  r.increasing_limit = NAN;
  EXPECT_FALSE(r.validate());
  r.increasing_limit = 0;
  EXPECT_TRUE(r.validate());
}

TEST(Recording, HeaderlessXYZGoesToThePrimarySensor) {
  TempDir dir;
  const auto p = dir.write("m.txt", "1 2 3\n4 5 6\n");
  LoadOptions o;
  o.primary = Sensor::magnetometer;
  o.required = {Sensor::magnetometer};
  auto rec = load_recording(p, o);
  ASSERT_TRUE(rec) << rec.error().message;
  EXPECT_EQ((*rec)[Sensor::magnetometer](0, 1), 4.0);
  EXPECT_FALSE(rec->has(Sensor::accelerometer));
}

TEST(Recording, MissingSensorColumnsAreAClearError) {
  TempDir dir;
  const auto p = dir.write("r.csv", "t,foo,bar\n0,1,2\n");
  LoadOptions o;
  o.required = {Sensor::magnetometer};
  auto rec = load_recording(p, o);
  ASSERT_FALSE(rec);
  EXPECT_EQ(rec.error().code, ErrorCode::bad_input);
  EXPECT_EQ(rec.error().message.rfind(p + ": found no magnetometer columns, expected mx,my,mz (or acc_x/gyro_x/mag_x "
                                          "style names); the file's columns are: t, foo, bar; name them with ",
                                      0),
            0u)
      << rec.error().message;
  EXPECT_TRUE(test::mentions(rec.error(), "LoadOptions::columns", "mx=N,my=N,mz=N")) << rec.error().message;
}

TEST(Recording, TimeUnits) {
  TempDir dir;
  const auto p = dir.write("r.csv", "t,ax,ay,az\n0,1,2,3\n5000000,1,2,3\n10000000,1,2,3\n");
  LoadOptions o;
  o.time_unit = TimeUnit::ns;
  auto rec = load_recording(p, o);
  ASSERT_TRUE(rec);
  EXPECT_NEAR(rec->rate_hz, 200.0, 1e-9);
  EXPECT_EQ(rec->t_ns[2], 10000000);
}

}  // namespace
}  // namespace triax::io
