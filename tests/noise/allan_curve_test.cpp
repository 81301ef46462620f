#include "triax/noise/allan_curve.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>

#include "test_helpers.hpp"
#include "triax/io/npy.hpp"
#include "triax/io/recording.hpp"

namespace triax {
namespace {

// A still gyroscope at 200 Hz with jittered stamps, written so that every value reads back
// exactly: the same samples as text and as a t x y z .npy.
struct StillFiles {
  std::string csv, npy;
  std::size_t rows = 0;
};

StillFiles write_still(const test::TempDir& dir, std::size_t rows, double spike = 0.0) {
  sim::Random rng(17);
  std::vector<std::array<double, 4>> data(rows);
  double walk = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    walk += 1e-5 * rng.normal();
    data[i][0] = 1000.0 + static_cast<double>(i) / 200.0 + 2e-5 * rng.uniform(-1.0, 1.0);
    for (std::size_t k = 1; k < 4; ++k) data[i][k] = 0.01 * static_cast<double>(k) + 3e-3 * rng.normal() + walk;
  }
  if (spike != 0.0) data[rows / 3][2] = spike;
  StillFiles f;
  f.rows = rows;
  f.csv = dir.file("still.csv");
  std::ofstream out(f.csv);
  out << "t,gx,gy,gz\n";
  for (const auto& r : data) out << fmt::format("{:.17g},{:.17g},{:.17g},{:.17g}\n", r[0], r[1], r[2], r[3]);
  out.close();
  f.npy = dir.file("still.npy");
  EXPECT_TRUE(io::write_npy(f.npy, rows, 4, [&](std::size_t i, double* o) {
    for (std::size_t k = 0; k < 4; ++k) o[k] = data[i][k];
  }));
  return f;
}

io::LoadOptions gyro_options() {
  io::LoadOptions o;
  o.required = {Sensor::gyroscope};
  o.primary = Sensor::gyroscope;
  return o;
}

AllanCurve loaded(const std::string& path, TimeWindow window = {}) {
  auto rec = io::load_recording(path, gyro_options());
  EXPECT_TRUE(rec) << rec.error().message;
  if (!window.all()) {
    std::size_t begin = 0, end = rec->size();
    while (begin < end && rec->time_s(begin) < window.start_s) ++begin;
    std::size_t e = begin;
    while (e < end && rec->time_s(e) < window.end_s) ++e;
    auto& x = *rec->sensors[Sensor::gyroscope];
    x = x.middleCols(static_cast<Eigen::Index>(begin), static_cast<Eigen::Index>(e - begin)).eval();
  }
  auto c = allan_of_recording(*rec, Sensor::gyroscope, {});
  EXPECT_TRUE(c) << c.error().message;
  return *c;
}

void expect_same(const AllanCurve& a, const AllanCurve& b) {
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.rate_hz, b.rate_hz);
  EXPECT_EQ(a.m, b.m);
  EXPECT_EQ(a.tau, b.tau);
  EXPECT_EQ(a.pairs, b.pairs);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(a.adev[k], b.adev[k]) << "axis " << k;
}

// A text recording is streamed, not loaded, and gives the loaded curve to the last bit; the
// same samples as a .npy give it too, whole or in a window.
TEST(AllanOptions, SayWhatIsWrongAndAreRefusedBeforeTheWork) {
  EXPECT_TRUE(AllanOptions{}.validate());
  AllanOptions o;
  o.per_decade = 0;
  EXPECT_EQ(o.validate().error().message, "0 averaging factors per decade: expected 1..1000");
  o = {};
  o.threads = -1;
  EXPECT_EQ(o.validate().error().message, "-1 threads: expected >= 0 (0: every core)");
  io::Recording rec;
  rec.rate_hz = 100;
  rec.sensors[Sensor::gyroscope] = Eigen::Matrix3Xd::Zero(3, 1000);
  auto curve = allan_of_recording(rec, Sensor::gyroscope, o);
  ASSERT_FALSE(curve);
  EXPECT_EQ(curve.error().message, "-1 threads: expected >= 0 (0: every core)");
}

TEST(AllanFile, StreamedTextAndNpyEqualTheLoadedCurve) {
  test::TempDir dir;
  const StillFiles f = write_still(dir, 300000);
  const AllanCurve reference = loaded(f.csv);
  EXPECT_NEAR(reference.rate_hz, 200.0, 1e-3);
  for (const auto& path : {f.csv, f.npy}) {
    auto c = allan_of_file(path, Sensor::gyroscope, gyro_options(), {});
    ASSERT_TRUE(c) << c.error().message;
    SCOPED_TRACE(path);
    expect_same(*c, reference);
  }
  const TimeWindow window{100.0, 1000.0};
  const AllanCurve part = loaded(f.csv, window);
  EXPECT_EQ(part.samples, 180000u);
  for (const auto& path : {f.csv, f.npy}) {
    auto c = allan_of_file(path, Sensor::gyroscope, gyro_options(), {}, window);
    ASSERT_TRUE(c) << c.error().message;
    SCOPED_TRACE(path);
    expect_same(*c, part);
  }
}

// A .npy whose long factors' history is not held: they come from cursors re-reading the
// file, the same phase values to the last bit, the sums added in another order (tiles of
// the cursors instead of the held blocks), so the same curve to rounding.
TEST(AllanFile, LongFactorsFromReReadingTheNpyEqualTheLoadedCurve) {
  test::TempDir dir;
  const StillFiles f = write_still(dir, 300000);
  const AllanCurve reference = loaded(f.csv);
  AllanOptions options;
  options.history_bytes = 3 * sizeof(double) * (3 * OverlappingAllan::kCheckpointEvery + 2000);
  for (int threads : {1, 2}) {
    options.threads = threads;
    auto c = allan_of_file(f.npy, Sensor::gyroscope, gyro_options(), options);
    ASSERT_TRUE(c) << c.error().message;
    EXPECT_EQ(c->m, reference.m);
    EXPECT_EQ(c->pairs, reference.pairs);
    EXPECT_EQ(c->rate_hz, reference.rate_hz);
    std::size_t long_factors = 0;
    for (std::size_t j = 0; j < c->m.size(); ++j) long_factors += c->m[j] > 1000 ? 1 : 0;
    EXPECT_GE(long_factors, 20u);
    for (std::size_t k = 0; k < 3; ++k) {
      ASSERT_EQ(c->adev[k].size(), reference.adev[k].size());
      for (std::size_t j = 0; j < c->m.size(); ++j) {
        EXPECT_NEAR(c->adev[k][j], reference.adev[k][j], 1e-12 * reference.adev[k][j])
            << "axis " << k << " m " << c->m[j];
      }
    }
  }
}

// A sample near the largest double would overflow the streamed sums: a second pass scales
// that axis, as the loaded path does, and the curve is finite and the same.
TEST(AllanFile, ASampleNearTheLargestDoubleIsScaledAsWhenLoaded) {
  test::TempDir dir;
  const StillFiles f = write_still(dir, 5000, 1e300);
  const AllanCurve reference = loaded(f.csv);
  auto c = allan_of_file(f.csv, Sensor::gyroscope, gyro_options(), {});
  ASSERT_TRUE(c) << c.error().message;
  expect_same(*c, reference);
  for (double d : c->adev[1]) EXPECT_TRUE(std::isfinite(d) && d > 1e290);
}

TEST(AllanFile, AWindowWithoutSamplesOrAnArrayWithAFallingClockIsRefused) {
  test::TempDir dir;
  const StillFiles f = write_still(dir, 1000);
  auto empty = allan_of_file(f.csv, Sensor::gyroscope, gyro_options(), {}, {50.0, 60.0});
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("no samples between 50 s and 60 s"), std::string::npos);
  const std::string npy = dir.file("back.npy");
  ASSERT_TRUE(io::write_npy(npy, 100, 4, [&](std::size_t i, double* o) {
    o[0] = i == 60 ? 0.1 : 0.01 * static_cast<double>(i);
    o[1] = o[2] = o[3] = 0.0;
  }));
  auto back = allan_of_file(npy, Sensor::gyroscope, gyro_options(), {});
  ASSERT_FALSE(back);
  EXPECT_NE(back.error().message.find("row 61: time 0.1 does not increase"), std::string::npos) << back.error().message;
}

}  // namespace
}  // namespace triax
