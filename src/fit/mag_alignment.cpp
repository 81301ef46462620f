#include "triax/fit/mag_alignment.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>

#include "upper_triangular_fit.hpp"

namespace triax {
namespace {

struct DipResidual {
  Eigen::Vector3d up, field;
  template <class T>
  bool operator()(const T* angle_axis, const T* c, T* r) const {
    const T h[3] = {T(field[0]), T(field[1]), T(field[2])};
    T rotated[3];
    ceres::AngleAxisRotatePoint(angle_axis, h, rotated);
    r[0] = T(up[0]) * rotated[0] + T(up[1]) * rotated[1] + T(up[2]) * rotated[2] - c[0];
    return true;
  }
};

// The 24 rotations that map the axes onto the axes (signed permutations, det +1).
std::vector<Eigen::Matrix3d> axis_rotations() {
  std::vector<Eigen::Matrix3d> out;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (const auto& p : perms) {
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
      for (int r = 0; r < 3; ++r) M(r, p[r]) = (signs >> r & 1) ? -1 : 1;
      if (M.determinant() > 0) out.push_back(M);
    }
  }
  return out;
}

}  // namespace

Expected<MagAlignment> align_magnetometer(const std::vector<Eigen::Vector3d>& up,
                                          const std::vector<Eigen::Vector3d>& field) {
  if (up.size() != field.size() || up.size() < 6) {
    return Error{fmt::format("aligning the magnetometer needs at least 6 still poses with both sensors; found {}",
                             std::min(up.size(), field.size()))};
  }
  double best_cost = INFINITY;
  double best_aa[3] = {0, 0, 0}, best_c = 0;
  for (const Eigen::Matrix3d& R0 : axis_rotations()) {
    const Eigen::AngleAxisd start(R0);
    double aa[3] = {start.angle() * start.axis()[0], start.angle() * start.axis()[1], start.angle() * start.axis()[2]};
    double c = 0;
    for (std::size_t k = 0; k < up.size(); ++k) c += up[k].dot(R0 * field[k]) / static_cast<double>(up.size());
    ceres::Problem problem;
    for (std::size_t k = 0; k < up.size(); ++k) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DipResidual, 1, 3, 1>(
                                   new DipResidual{up[k].normalized(), field[k].normalized()}),
                               nullptr, aa, &c);
    }
    ceres::Solver::Options solver = detail::precise_solver_options(100, 1);
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    if (!summary.IsSolutionUsable() || summary.final_cost >= best_cost) continue;
    best_cost = summary.final_cost;
    std::copy(aa, aa + 3, best_aa);
    best_c = c;
  }
  if (!std::isfinite(best_cost)) return Error{"aligning the magnetometer: the solver found no rotation"};
  MagAlignment a;
  ceres::AngleAxisToRotationMatrix(best_aa, ceres::ColumnMajorAdapter3x3(a.R.data()));
  const double n = static_cast<double>(up.size());
  const double sigma2 = 2 * best_cost / std::max(1.0, n - 4);
  const double deg = 180 / M_PI;
  const double c = std::clamp(best_c, -1.0, 1.0);
  a.dip_deg = std::asin(-c) * deg;
  a.residual_rms_deg = std::sqrt(2 * best_cost / n) / std::sqrt(std::max(1e-12, 1 - c * c)) * deg;
  // The covariance of (e, c) for R = exp([e]x) R^ (angles about the accelerometer's axes,
  // the frame the IMU's A is rotated in): r_k = g_k . (e x R^ h_k) + ..., so the row is
  // (R^ h_k x g_k, -1). Not through the angle-axis parameters: near half a turn their
  // covariance misstates the rotation's (0.7 of the variance measured).
  Eigen::Matrix4d information = Eigen::Matrix4d::Zero();
  for (std::size_t k = 0; k < up.size(); ++k) {
    Eigen::Vector4d row;
    row << (a.R * field[k].normalized()).cross(up[k].normalized()), -1.0;
    information += row * row.transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix4d> lu(information);
  if (lu.isInvertible()) {
    const Eigen::Matrix4d cov = sigma2 * lu.inverse();
    for (int k = 0; k < 3; ++k) a.rotation_std_deg[k] = std::sqrt(std::max(0.0, cov(k, k))) * deg;
    a.dip_std_deg = std::sqrt(std::max(0.0, cov(3, 3))) / std::sqrt(std::max(1e-12, 1 - c * c)) * deg;
  }
  return a;
}

}  // namespace triax
