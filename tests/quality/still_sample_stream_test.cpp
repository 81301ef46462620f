#include "triax/quality/still_sample_stream.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "triax/io/recording.hpp"
#include "triax/io/sensor_stream.hpp"
#include "triax/quality/gravity_field_angle.hpp"
#include "triax/sim/random.hpp"

namespace triax {
namespace {

// A hand-held turn's accelerometer: gravity of norm `g` in a wandering direction, plus
// motion (larger in stretches), and a field at a fixed angle from gravity.
struct Turned {
  Eigen::Matrix3Xd acc, mag;
};
Turned turned(Eigen::Index n, double g, std::uint64_t seed) {
  sim::Random rng(seed);
  Turned t{Eigen::Matrix3Xd(3, n), Eigen::Matrix3Xd(3, n)};
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d up = rng.unit_vector();
    const double motion = (i / 700) % 3 == 0 ? 0.004 : 0.05;
    t.acc.col(i) = g * up + g * motion * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    t.mag.col(i) = 48 * (0.4 * up + 0.9 * up.cross(rng.unit_vector()).normalized()) + Eigen::Vector3d(5, -3, 2);
  }
  return t;
}

// Streamed in blocks of uneven sizes, as the reader hands them over.
StillSampleStream streamed(const Turned& t, const Calibration* accel, std::size_t expected) {
  StillSampleStream stream(accel);
  sim::Random rng(99);
  for (Eigen::Index first = 0; first < t.acc.cols();) {
    const Eigen::Index rows =
        std::min<Eigen::Index>(t.acc.cols() - first, 1 + static_cast<Eigen::Index>(rng.uniform() * 9000));
    stream.add(t.acc.middleCols(first, rows), t.mag.middleCols(first, rows), expected);
    first += rows;
  }
  return stream;
}

// What the stream finds is what find_still_samples finds on the whole recording, bit for
// bit, and the angles over its kept samples are those over the whole recording.
void expect_same_as_whole(const Turned& t, const Calibration* accel, std::size_t expected) {
  const StillSampleStream stream = streamed(t, accel, expected);
  const auto whole = find_still_samples(t.acc, accel);
  ASSERT_TRUE(whole) << whole.error().message;
  const auto still = stream.finish();
  ASSERT_TRUE(still);
  ASSERT_EQ(still->index.size(), whole->index.size());
  EXPECT_LT(stream.kept(), static_cast<std::size_t>(t.acc.cols()));  // the point: not every sample held
  for (std::size_t k = 0; k < whole->index.size(); ++k) {
    ASSERT_EQ(still->gravity_norm[k], whole->gravity_norm[k]) << k;
    ASSERT_EQ(stream.accelerometer().col(still->index[k]), t.acc.col(whole->index[k])) << k;
    ASSERT_EQ(stream.magnetometer().col(still->index[k]), t.mag.col(whole->index[k])) << k;
  }
  Calibration cal;
  cal.A = Eigen::Matrix3d::Identity();
  cal.b = Eigen::Vector3d(5, -3, 2);
  const auto ours = gravity_field_angles(stream.accelerometer(), stream.magnetometer(), *still, {&cal});
  const auto theirs = gravity_field_angles(t.acc, t.mag, *whole, {&cal});
  ASSERT_TRUE(ours && theirs);
  EXPECT_EQ((*ours)[0].samples, (*theirs)[0].samples);
  EXPECT_EQ((*ours)[0].mean_deg, (*theirs)[0].mean_deg);
  EXPECT_EQ((*ours)[0].spread_deg, (*theirs)[0].spread_deg);
}

TEST(StillSampleStream, FindsWhatTheWholeRecordingGives) {
  const Turned t = turned(200000, 9.81, 1);
  expect_same_as_whole(t, nullptr, 200000);
  expect_same_as_whole(t, nullptr, 0);  // no estimate of the length: the same, moved as it grows
}

TEST(StillSampleStream, FindsWhatTheWholeRecordingGivesWithTheAccelerometerCalibrated) {
  const Turned t = turned(50000, 1.0, 2);
  Calibration accel;
  accel.A << 1.02, 0.01, 0, 0, 0.98, 0.02, 0, 0, 1.01;
  accel.b = Eigen::Vector3d(0.03, -0.02, 0.05);
  expect_same_as_whole(t, &accel, 60000);
}

// Too few rows for a window: all of them held, the same answer.
TEST(StillSampleStream, AShortRecordingIsHeldWhole) {
  const Turned t = turned(3000, 9.81, 3);
  const StillSampleStream stream = streamed(t, nullptr, 3000);
  EXPECT_EQ(stream.kept(), 3000u);
  const auto still = stream.finish();
  const auto whole = find_still_samples(t.acc);
  ASSERT_TRUE(still && whole);
  EXPECT_EQ(still->index, whole->index);
  EXPECT_EQ(still->gravity_norm, whole->gravity_norm);
}

// A recording whose first rows are not like the rest (still on a table at one norm, then
// turned where the accelerometer reads 15 % more): the window placed by the first rows
// misses the still samples, and the stream says so instead of giving a wrong answer.
TEST(StillSampleStream, AWindowThatMissesIsRefusedNotGuessed) {
  Turned t = turned(40000, 9.81, 4);
  t.acc.rightCols(30000) *= 1.15;
  const StillSampleStream stream = streamed(t, nullptr, 40000);
  EXPECT_FALSE(stream.finish());
  EXPECT_FALSE(StillSampleStream().finish());  // nothing streamed
}

// The two sensors' blocks of different lengths are not the same instants: nothing is read
// past the shorter, and finish gives none.
TEST(StillSampleStream, BlocksOfDifferentLengthsGiveNone) {
  const Turned t = turned(5000, 9.81, 6);
  StillSampleStream stream;
  stream.add(t.acc.leftCols(3000), t.mag.leftCols(3000));
  EXPECT_TRUE(stream.finish());
  stream.add(t.acc.middleCols(3000, 2000), t.mag.middleCols(3000, 1000));
  EXPECT_FALSE(stream.finish());
}

// The window's edge next to the still samples' edge: a median within the margin of the
// first rows' still gives the whole recording's answer; past it, none.
TEST(StillSampleStream, TheWindowHoldsTheStillSamplesOrRefuses) {
  int refused = 0;
  for (const double later : {1.004, 1.008, 1.02, 1.05}) {
    Turned t = turned(60000, 9.81, 5);
    t.acc.rightCols(50000) *= later;  // past the first eighth that places the window
    const StillSampleStream stream = streamed(t, nullptr, 60000);
    const auto whole = find_still_samples(t.acc);
    ASSERT_TRUE(whole);
    if (const auto still = stream.finish()) {
      EXPECT_EQ(still->gravity_norm, whole->gravity_norm) << later;
    } else {
      EXPECT_GT(later, 1.005) << "a median 0.4 % from the first rows' is well inside the 1 % margin";
      ++refused;
    }
  }
  EXPECT_GE(refused, 2);  // 2 % and 5 % are past it
}

// A real hand-held recording (12,000 rows of a phone turned about), streamed from its file:
// the window of its first rows holds its still samples, and the two sensors read together
// block by block are the rows load_recording gives.
TEST(StillSampleStream, ARealRecordingStreamedFromItsFileFindsWhatItsWholeRecordingGives) {
  const std::string path = TRIAX_TEST_DATA "/real/ck_explorer_acc_mag_log.csv";
  io::LoadOptions o;
  o.required = {Sensor::accelerometer, Sensor::magnetometer};
  const auto rec = io::load_recording(path, o);
  ASSERT_TRUE(rec) << rec.error().message;
  StillSampleStream stream;
  std::size_t rows = 0;
  constexpr Sensor sensors[] = {Sensor::accelerometer, Sensor::magnetometer};
  const auto read = io::stream_text_sensors(path, sensors, o, [&](std::span<const Samples> blocks, std::size_t) {
    ASSERT_EQ(blocks.size(), 2u);
    const auto n = blocks[0].cols();
    EXPECT_EQ(blocks[0], (*rec)[Sensor::accelerometer].middleCols(static_cast<Eigen::Index>(rows), n));
    EXPECT_EQ(blocks[1], (*rec)[Sensor::magnetometer].middleCols(static_cast<Eigen::Index>(rows), n));
    stream.add(blocks[0], blocks[1]);
    rows += static_cast<std::size_t>(n);
  });
  ASSERT_TRUE(read) << read.error().message;
  EXPECT_EQ(rows, rec->size());
  const auto still = stream.finish();
  const auto whole = find_still_samples((*rec)[Sensor::accelerometer]);
  ASSERT_TRUE(still && whole);
  EXPECT_GT(whole->index.size(), 1000u);
  EXPECT_EQ(still->gravity_norm, whole->gravity_norm);
  EXPECT_LT(stream.kept(), rows);
}

// A sensor's columns missing: the error load_recording gives, naming it.
TEST(StillSampleStream, TheStreamOfTwoSensorsNamesAMissingOne) {
  const std::string path = TRIAX_TEST_DATA "/real/qmc5883l_filtered_raw_data.csv";
  constexpr Sensor sensors[] = {Sensor::accelerometer, Sensor::magnetometer};
  const auto read = io::stream_text_sensors(path, sensors, {}, [](std::span<const Samples>, std::size_t) {});
  ASSERT_FALSE(read);
  EXPECT_NE(read.error().message.find("accelerometer"), std::string::npos) << read.error().message;
}

}  // namespace
}  // namespace triax
