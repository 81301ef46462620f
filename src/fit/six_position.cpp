#include "triax/fit/six_position.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>

#include "triax/quality/residuals.hpp"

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

Expected<Calibration> fit_six_position(const Eigen::Matrix3Xd& acc, const std::vector<StaticInterval>& intervals,
                                       const FitOptions& options) {
  if (auto why = options.validate(); !why.empty()) return Error{why};
  const double g = options.reference > 0 ? options.reference : 1.0;
  if (intervals.size() < 6) {
    return Error{fmt::format("six-position needs six still poses (each axis up and down); found {} still interval{}",
                             intervals.size(), intervals.size() == 1 ? "" : "s")};
  }
  const AxisAssignment assignment = assign_axes(interval_means(intervals, Sensor::accelerometer));
  if (const std::string missing = assignment.missing(); !missing.empty()) {
    return Error{
        fmt::format("six-position needs every axis up and down; no still pose shows {} "
                    "(found {} intervals); use --method norm for arbitrary poses",
                    missing, intervals.size())};
  }
  Eigen::Matrix3Xd samples, expected;
  six_position_samples(acc, intervals, g, samples, expected);
  const Eigen::Index n = samples.cols();
  const Eigen::Vector3d mu = options.center ? Eigen::Vector3d(samples.rowwise().mean()) : Eigen::Vector3d::Zero();
  Eigen::MatrixX4d X(n, 4);
  X.leftCols<3>() = (samples.colwise() - mu).transpose();
  X.col(3).setConstant(-1.0);
  const Eigen::MatrixX3d Y = expected.transpose();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixX4d> qr(X);
  if (qr.rank() < 4) return Error{"six-position: the still samples do not determine the model (rank-deficient)"};
  const Eigen::Matrix<double, 4, 3> beta = qr.solve(Y);

  Calibration cal = new_calibration(Sensor::accelerometer, "six-position", options, g);
  cal.A = beta.topRows<3>().transpose();
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(cal.A);
  if (!lu.isInvertible()) return Error{"six-position: the fitted A is singular"};
  cal.b = mu + lu.solve(Eigen::Vector3d(beta.row(3).transpose()));
  cal.samples = static_cast<std::size_t>(n);
  cal.intervals = intervals.size();
  // Standard errors of A from the least-squares covariance sigma_j^2 (X^T X)^-1.
  const Eigen::MatrixX3d residual = X * beta - Y;
  const double dof = static_cast<double>(n) - 4.0;
  if (dof > 0) {
    const Eigen::Matrix4d XtX_inv = (X.transpose() * X).inverse();
    Eigen::Matrix3d A_std;
    for (int j = 0; j < 3; ++j) {
      const double sigma2 = residual.col(j).squaredNorm() / dof;
      for (int k = 0; k < 3; ++k) A_std(j, k) = std::sqrt(sigma2 * XtX_inv(k, k));
    }
    cal.A_std = A_std;
  }
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    if (assignment.off_axis_deg[i] > 10.0) {
      cal.warnings.push_back(
          fmt::format("still interval {} is {:.1f} deg off its axis ({}): six-position assumes "
                      "axis-aligned poses; --method norm does not",
                      i + 1, assignment.off_axis_deg[i], kDirectionNames[assignment.direction[i]]));
    }
  }
  cal.stats.norm_rms_before = norm_rms(samples, g);
  cal.stats.norm_rms_after = norm_rms(samples, cal);
  cal.stats.axis_rms_after = axis_rms(samples, expected, cal);
  cal.stats.condition = qr.maxPivot() / std::max(std::abs(qr.matrixR()(3, 3)), 1e-300);
  return cal;
}

}  // namespace triax
