#include "triax/static/pose_axes.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

namespace triax {
namespace {

constexpr const char* kDirectionNames[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};

// The centre the poses are seen from: a sphere through the means (|m|^2 = 2 c.m + k,
// linear least squares) when they span 3-D, which stays right when a direction is
// missing; else the per-axis midrange.
Eigen::Vector3d pose_centre(const std::vector<Eigen::Vector3d>& means) {
  Eigen::Vector3d lo = means.front(), hi = means.front();
  for (const auto& m : means) {
    lo = lo.cwiseMin(m);
    hi = hi.cwiseMax(m);
  }
  const Eigen::Vector3d midrange = (lo + hi) / 2;
  if (means.size() < 4) return midrange;
  const double scale = std::max((hi - lo).maxCoeff(), 1e-300);
  Eigen::MatrixX4d X(static_cast<Eigen::Index>(means.size()), 4);
  Eigen::VectorXd y(static_cast<Eigen::Index>(means.size()));
  for (std::size_t i = 0; i < means.size(); ++i) {
    const Eigen::Vector3d u = (means[i] - midrange) / scale;
    X.row(static_cast<Eigen::Index>(i)) << 2 * u.x(), 2 * u.y(), 2 * u.z(), 1.0;
    y[static_cast<Eigen::Index>(i)] = u.squaredNorm();
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixX4d> qr(X);
  qr.setThreshold(1e-6);
  if (qr.rank() < 4) return midrange;
  const Eigen::Vector4d c = qr.solve(y);
  return midrange + scale * c.head<3>();
}

}  // namespace

const char* axis_name(int direction) { return kDirectionNames[direction]; }

std::string AxisAssignment::missing() const {
  std::string out;
  for (int d = 0; d < 6; ++d) {
    if (count[static_cast<std::size_t>(d)] == 0) out += (out.empty() ? "" : ", ") + std::string(kDirectionNames[d]);
  }
  return out;
}

AxisAssignment assign_axes(const std::vector<Eigen::Vector3d>& means) {
  AxisAssignment a;
  if (means.empty()) return a;
  const Eigen::Vector3d centre = pose_centre(means);
  for (const auto& m : means) {
    const Eigen::Vector3d d = m - centre;
    Eigen::Index axis = 0;
    d.cwiseAbs().maxCoeff(&axis);
    const int direction = static_cast<int>(2 * axis + (d[axis] < 0 ? 1 : 0));
    const double cosine = std::abs(d[axis]) / std::max(d.norm(), 1e-300);
    a.direction.push_back(direction);
    a.off_axis_deg.push_back(std::acos(std::min(1.0, cosine)) * 180.0 / 3.14159265358979323846);
    ++a.count[static_cast<std::size_t>(direction)];
  }
  return a;
}

bool is_six_position(const AxisAssignment& a, double max_deg) {
  if (!a.missing().empty()) return false;
  for (double deg : a.off_axis_deg) {
    if (deg > max_deg) return false;
  }
  return true;
}

Eigen::Vector3d axis_vector(int direction, double g) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  v[direction / 2] = direction % 2 == 0 ? g : -g;
  return v;
}

void six_position_samples(const Eigen::Matrix3Xd& acc, const std::vector<StaticInterval>& intervals, double g,
                          Eigen::Matrix3Xd& samples, Eigen::Matrix3Xd& expected) {
  const AxisAssignment a = assign_axes(interval_means(intervals, Sensor::accelerometer));
  Eigen::Index total = 0;
  for (const auto& iv : intervals) total += static_cast<Eigen::Index>(iv.size());
  samples.resize(3, total);
  expected.resize(3, total);
  Eigen::Index k = 0;
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    const auto n = static_cast<Eigen::Index>(intervals[i].size());
    samples.middleCols(k, n) = acc.middleCols(static_cast<Eigen::Index>(intervals[i].begin), n);
    expected.middleCols(k, n) = axis_vector(a.direction[i], g).replicate(1, n);
    k += n;
  }
}

Eigen::Matrix3Xd still_samples(const Eigen::Matrix3Xd& x, const std::vector<StaticInterval>& intervals) {
  Eigen::Index total = 0;
  for (const auto& iv : intervals) total += static_cast<Eigen::Index>(iv.size());
  Eigen::Matrix3Xd out(3, total);
  Eigen::Index k = 0;
  for (const auto& iv : intervals) {
    const auto n = static_cast<Eigen::Index>(iv.size());
    out.middleCols(k, n) = x.middleCols(static_cast<Eigen::Index>(iv.begin), n);
    k += n;
  }
  return out;
}

}  // namespace triax
