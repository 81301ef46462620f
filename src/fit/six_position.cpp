#include "triax/fit/six_position.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>

#include "triax/quality/residuals.hpp"

namespace triax {
Expected<Calibration> fit_six_position(const Eigen::Matrix3Xd& acc, const std::vector<StaticInterval>& intervals,
                                       const FitOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  const double g = options.reference > 0 ? options.reference : 1.0;
  if (intervals.size() < 6) {
    return Error{fmt::format("six-position needs six still poses (each axis up and down); found {} still interval{}",
                             intervals.size(), intervals.size() == 1 ? "" : "s")};
  }
  const AxisAssignment assignment = assign_axes(interval_means(intervals, Sensor::accelerometer));
  if (const std::string missing = assignment.missing(); !missing.empty()) {
    return (Message{} << fmt::format("six-position needs every axis up and down; no still pose shows {} "
                                     "(found {} intervals); use ",
                                     missing, intervals.size())
                      << mention("CalibrateOptions::method", "norm") << " for arbitrary poses")
        .error(ErrorCode::not_determined);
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
  // Standard errors from the least-squares covariance sigma_j^2 (X^T X)^-1 of each output
  // row j's (A_j, c_j). b = mu + A^-1 c moves by A^-1 (dc - dA d) with d = b - mu: row j of
  // that is w . d(beta_j), w = (-d, 1), independent across rows.
  const Eigen::MatrixX3d residual = X * beta - Y;
  const double dof = static_cast<double>(n) - 4.0;
  if (dof > 0) {
    const Eigen::Matrix4d XtX_inv = (X.transpose() * X).inverse();
    Eigen::Matrix3d A_std;
    Eigen::Vector4d w;
    w << -(cal.b - mu), 1.0;
    Eigen::Vector3d row_variance;
    for (int j = 0; j < 3; ++j) {
      const double sigma2 = residual.col(j).squaredNorm() / dof;
      for (int k = 0; k < 3; ++k) A_std(j, k) = std::sqrt(sigma2 * XtX_inv(k, k));
      row_variance[j] = sigma2 * w.dot(XtX_inv * w);
    }
    const Eigen::Matrix3d A_inv = lu.inverse();
    cal.A_std = A_std;
    cal.b_std = (A_inv * row_variance.asDiagonal() * A_inv.transpose()).diagonal().cwiseSqrt();
  }
  for (std::size_t i = 0; i < intervals.size(); ++i) {
    if (assignment.off_axis_deg[i] > 10.0) {
      cal.warnings.push_back(
          fmt::format("still interval {} is {:.1f} deg off its axis ({}): six-position assumes "
                      "axis-aligned poses; the norm method does not",
                      i + 1, assignment.off_axis_deg[i], axis_name(assignment.direction[i])));
    }
  }
  cal.stats.norm_rms_before = norm_rms(samples, g);
  cal.stats.norm_rms_after = norm_rms(samples, cal);
  cal.stats.axis_rms_after = axis_rms(samples, expected, cal);
  cal.stats.condition = qr.maxPivot() / std::max(std::abs(qr.matrixR()(3, 3)), 1e-300);
  return cal;
}

}  // namespace triax
