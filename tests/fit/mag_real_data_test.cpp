// The magnetometer's standard errors on real sensors (tests/data/real): a recording split
// into two parts in time, each calibrated on its own with the defaults, must give offsets
// that differ as their errors say. z = (b1 - b2) / sqrt(s1^2 + s2^2) per axis is N(0, 1)
// when the errors are honest; the white-noise errors alone gave RMS z of 13 and |z| up to 28
// on these recordings. Two splits each: the halves, and alternating quarters (Q1 + Q3 against
// Q2 + Q4), which see the same motion at different times.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "triax/fit/ellipsoid_li.hpp"
#include "triax/fit/mag_calibrator.hpp"
#include "triax/io/recording.hpp"
#include "triax/quality/gravity_field_angle.hpp"
#include "triax/quality/residuals.hpp"

namespace triax {
namespace {

struct Part {
  Eigen::Vector3d b, b_std, b_std_white;
};

Part calibrate_part(const Eigen::Matrix3Xd& x) {
  MagCalibrator c{MagCalibratorOptions{}};
  c.add(x);
  auto cal = c.finish();
  EXPECT_TRUE(cal) << cal.error().message;
  if (!cal) return {};
  return {cal->b, *cal->b_std, *cal->magnetometer_quality->b_std_white};
}

// The samples of the quarters whose bit is set in `quarters` (1: Q1, 2: Q2, 4: Q3, 8: Q4).
Eigen::Matrix3Xd quarters_of(const Eigen::Matrix3Xd& x, int quarters) {
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    if (quarters & (1 << (4 * i / x.cols()))) keep.push_back(i);
  }
  return x(Eigen::all, keep);
}

struct SplitZ {
  std::vector<double> honest, white;
};

// The QMC5883L files start with a "Fs,50.00" preamble, found without skip_lines.
SplitZ split_z(const std::string& file) {
  io::LoadOptions lo;
  lo.required = {Sensor::magnetometer};
  lo.only_required = true;
  lo.read_time = false;
  auto rec = io::load_recording(std::string(TRIAX_TEST_DATA) + "/real/" + file, lo);
  EXPECT_TRUE(rec) << rec.error().message;
  SplitZ z;
  if (!rec) return z;
  const Eigen::Matrix3Xd& x = (*rec)[Sensor::magnetometer];
  for (const auto& [one, other] : {std::pair{1 | 2, 4 | 8}, std::pair{1 | 4, 2 | 8}}) {
    const Part p = calibrate_part(quarters_of(x, one)), q = calibrate_part(quarters_of(x, other));
    for (int k = 0; k < 3; ++k) {
      z.honest.push_back((p.b[k] - q.b[k]) / std::hypot(p.b_std[k], q.b_std[k]));
      z.white.push_back((p.b[k] - q.b[k]) / std::hypot(p.b_std_white[k], q.b_std_white[k]));
    }
  }
  return z;
}

double rms(const std::vector<double>& v) {
  double s = 0;
  for (double e : v) s += e * e;
  return std::sqrt(s / static_cast<double>(v.size()));
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double e : v) m = std::max(m, std::abs(e));
  return m;
}

TEST(MagRealData, SplitOffsetsAgreeWithinTheirErrors) {
  const struct {
    const char* file;
  } recordings[] = {
      {"ck_explorer_acc_mag_log.csv"}, {"qmc5883l_filtered_raw_data.csv"}, {"qmc5883l_noisy_raw_data.csv"}};
  std::vector<double> all;
  for (const auto& r : recordings) {
    const SplitZ z = split_z(r.file);
    ASSERT_EQ(z.honest.size(), 6u) << r.file;
    std::string text;
    for (const double e : z.honest) text += fmt::format(" {:.2f}", e);
    std::string white;
    for (const double e : z.white) white += fmt::format(" {:.1f}", e);
    RecordProperty(std::string(r.file) + " white", white);
    // Each recording on its own: no |z| beyond 4.5, and the white-noise figure shown wrong.
    EXPECT_LT(max_abs(z.honest), 4.5) << r.file << " z:" << text;
    EXPECT_GT(rms(z.white), 2.0) << r.file << ": the white-noise errors were honest here; the test lost its point";
    all.insert(all.end(), z.honest.begin(), z.honest.end());
    RecordProperty(r.file, text);
  }
  EXPECT_GT(rms(all), 0.5);
  EXPECT_LT(rms(all), 2.0);
}

io::Recording load_real(const std::string& file) {
  io::LoadOptions lo;
  lo.read_time = false;
  auto rec = io::load_recording(std::string(TRIAX_TEST_DATA) + "/real/" + file, lo);
  EXPECT_TRUE(rec) << rec.error().message;
  return rec ? std::move(*rec) : io::Recording{};
}

// The QMC5883L's offset in raw counts is 6.1x its field, beyond ArduPilot's 3.6x: by default
// it calibrates, no worse than li (0.0295 and 0.0663 on the two files), with a warning naming
// the figure and the limit.
TEST(MagRealData, DefaultsCalibrateTheQmc5883l) {
  for (const char* file : {"qmc5883l_filtered_raw_data.csv", "qmc5883l_noisy_raw_data.csv"}) {
    const io::Recording rec = load_real(file);
    ASSERT_TRUE(rec.has(Sensor::magnetometer)) << file;
    MagCalibrator c{MagCalibratorOptions{}};
    c.add(rec[Sensor::magnetometer]);
    auto cal = c.finish();
    ASSERT_TRUE(cal) << file << ": " << cal.error().message;
    auto li = fit_li(Sensor::magnetometer, rec[Sensor::magnetometer], FitOptions{});
    ASSERT_TRUE(li) << li.error().message;
    const Eigen::Matrix3Xd& x = rec[Sensor::magnetometer];
    EXPECT_LE(norm_rms(x, *cal), norm_rms(x, *li)) << file;
    bool offset_warned = false;
    for (const auto& w : cal->warnings)
      offset_warned = offset_warned || w.find("the limit is 3.6x") != std::string::npos;
    EXPECT_TRUE(offset_warned) << file;
  }
}

// The independent check: the angle between gravity and the calibrated field over the still
// samples of a real tumble, for the default and for li on the same samples. On this full
// sphere li is nearly efficient and the two agree (2.308 and 2.310 deg over 5455 samples; the
// spread left is the accelerometer's and the two sensors' misalignment): no worse within 1 %.
TEST(MagRealData, GravityFieldAngleSpreadNoWorseThanLi) {
  const io::Recording rec = load_real("ck_explorer_acc_mag_log.csv");
  ASSERT_TRUE(rec.has(Sensor::accelerometer) && rec.has(Sensor::magnetometer));
  MagCalibrator c{MagCalibratorOptions{}};
  c.add(rec[Sensor::magnetometer]);
  auto ours = c.finish();
  ASSERT_TRUE(ours) << ours.error().message;
  FitOptions fo;
  fo.reference = ours->reference;
  auto li = fit_li(Sensor::magnetometer, rec[Sensor::magnetometer], fo);
  ASSERT_TRUE(li) << li.error().message;
  const auto a = gravity_field_angle(rec[Sensor::accelerometer], rec[Sensor::magnetometer], *ours);
  const auto b = gravity_field_angle(rec[Sensor::accelerometer], rec[Sensor::magnetometer], *li);
  ASSERT_TRUE(a && b);
  RecordProperty("spread_default_deg", std::to_string(a->spread_deg));
  RecordProperty("spread_li_deg", std::to_string(b->spread_deg));
  RecordProperty("samples", std::to_string(a->samples));
  RecordProperty("mean_deg", std::to_string(a->mean_deg));
  EXPECT_GT(a->samples, 1000u);
  EXPECT_LE(a->spread_deg, 1.01 * b->spread_deg);
  // The README's dip for this data: 72 deg between the accelerometer and the field.
  EXPECT_NEAR(a->mean_deg, 72.0, 2.0);
}

}  // namespace
}  // namespace triax
