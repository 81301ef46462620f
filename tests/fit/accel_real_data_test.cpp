// The accelerometer's standard errors on a real sensor: the imu_tk Xsens recording
// (../shared/data/imu_tk_xsens, 512 s, 37 poses), cut at 55 % of its length, each part
// calibrated on its own with `norm`. Every entry of A and b must agree between the parts
// within 3 of its combined standard error; treating the samples as independent put offsets
// 4-6 and matrix entries 3-7 standard errors apart.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "triax/fit/calibrate.hpp"
#include "triax/io/recording.hpp"

namespace triax {
namespace {

io::Recording slice(const io::Recording& rec, std::size_t begin, std::size_t end) {
  io::Recording out;
  out.path = rec.path;
  out.rate_hz = rec.rate_hz;
  out.t_ns.assign(rec.t_ns.begin() + static_cast<std::ptrdiff_t>(begin),
                  rec.t_ns.begin() + static_cast<std::ptrdiff_t>(end));
  for (Sensor s : kAllSensors) {
    if (rec.has(s))
      out.sensors[s] = rec[s].middleCols(static_cast<Eigen::Index>(begin), static_cast<Eigen::Index>(end - begin));
  }
  return out;
}

TEST(AccelRealData, XsensSplitAgreesWithinTheErrors) {
  const std::string path = std::string(TRIAX_SHARED_DATA) + "/imu_tk_xsens/xsens_acc.mat";
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing: the shared data belong beside the repository";
  io::LoadOptions lo;
  lo.primary = Sensor::accelerometer;
  lo.required = {Sensor::accelerometer};
  auto rec = io::load_recording(path, lo);
  ASSERT_TRUE(rec) << rec.error().message;
  const std::size_t cut = rec->size() * 55 / 100;
  CalibrateOptions co;
  co.method = Method::norm;
  co.fit.reference = 9.81744;
  auto first = calibrate(slice(*rec, 0, cut), Sensor::accelerometer, co);
  auto second = calibrate(slice(*rec, cut, rec->size()), Sensor::accelerometer, co);
  ASSERT_TRUE(first) << first.error().message;
  ASSERT_TRUE(second) << second.error().message;
  const Calibration &p = first->calibration, &q = second->calibration;
  ASSERT_TRUE(p.A_std && p.b_std && q.A_std && q.b_std);
  EXPECT_GE(p.intervals, 9u);
  EXPECT_GE(q.intervals, 9u);
  std::string text;
  for (int r = 0; r < 3; ++r) {
    const double zb = (p.b[r] - q.b[r]) / std::hypot((*p.b_std)[r], (*q.b_std)[r]);
    EXPECT_LT(std::abs(zb), 3.0) << "b[" << r << "]";
    text += fmt::format(" b{}={:.2f}", r, zb);
    for (int c = r; c < 3; ++c) {
      const double za = (p.A(r, c) - q.A(r, c)) / std::hypot((*p.A_std)(r, c), (*q.A_std)(r, c));
      EXPECT_LT(std::abs(za), 3.0) << "A(" << r << "," << c << ")";
      text += fmt::format(" A{}{}={:.2f}", r, c, za);
    }
  }
  RecordProperty("z", text);
}

}  // namespace
}  // namespace triax
