#include "triax/fit/gyro_rotation.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>

#include "option_checks.hpp"
#include "sandwich_covariance.hpp"
#include "upper_triangular_fit.hpp"

namespace triax {
namespace {

// q (0, w) / 2 for q = (w, x, y, z).
template <class T>
void quaternion_rate(const T* q, const T* w, T* dq) {
  dq[0] = T(-0.5) * (q[1] * w[0] + q[2] * w[1] + q[3] * w[2]);
  dq[1] = T(0.5) * (q[0] * w[0] + q[2] * w[2] - q[3] * w[1]);
  dq[2] = T(0.5) * (q[0] * w[1] + q[3] * w[0] - q[1] * w[2]);
  dq[3] = T(0.5) * (q[0] * w[2] + q[1] * w[1] - q[2] * w[0]);
}

// Integrates A (w - b) over samples [first, last]; q is the rotation from the body frame at
// `first` to the body frame now.
template <class T>
void integrate(const Eigen::Matrix3Xd& gyro, const std::vector<double>& t, std::size_t first, std::size_t last,
               const T* A, const Eigen::Vector3d& b, T* q) {
  q[0] = T(1), q[1] = T(0), q[2] = T(0), q[3] = T(0);
  auto rate = [&](std::size_t i, T* w) {
    const Eigen::Vector3d u = gyro.col(static_cast<Eigen::Index>(i)) - b;
    for (int r = 0; r < 3; ++r) w[r] = A[3 * r] * u[0] + A[3 * r + 1] * u[1] + A[3 * r + 2] * u[2];
  };
  T w0[3], w1[3], wm[3];
  rate(first, w0);
  for (std::size_t i = first; i < last; ++i) {
    const T dt(t[i + 1] - t[i]);
    rate(i + 1, w1);
    for (int k = 0; k < 3; ++k) wm[k] = T(0.5) * (w0[k] + w1[k]);
    T k1[4], k2[4], k3[4], k4[4], tmp[4];
    quaternion_rate(q, w0, k1);
    for (int k = 0; k < 4; ++k) tmp[k] = q[k] + T(0.5) * dt * k1[k];
    quaternion_rate(tmp, wm, k2);
    for (int k = 0; k < 4; ++k) tmp[k] = q[k] + T(0.5) * dt * k2[k];
    quaternion_rate(tmp, wm, k3);
    for (int k = 0; k < 4; ++k) tmp[k] = q[k] + dt * k3[k];
    quaternion_rate(tmp, w1, k4);
    for (int k = 0; k < 4; ++k) q[k] += dt / T(6) * (k1[k] + T(2) * k2[k] + T(2) * k3[k] + k4[k]);
    using std::sqrt;
    const T norm = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int k = 0; k < 4; ++k) q[k] /= norm;
    for (int k = 0; k < 3; ++k) w0[k] = w1[k];
  }
}

// Delta^T v for the unit quaternion Delta = q: the conjugate rotation.
template <class T>
void rotate_back(const T* q, const Eigen::Vector3d& v, T* out) {
  const T conj[4] = {q[0], -q[1], -q[2], -q[3]};
  const T p[3] = {T(v[0]), T(v[1]), T(v[2])};
  ceres::UnitQuaternionRotatePoint(conj, p, out);
}

struct TurnResidual {
  const Eigen::Matrix3Xd* gyro;
  const std::vector<double>* t;
  PoseTurn turn;
  Eigen::Vector3d bias;
  template <class T>
  bool operator()(const T* A, T* r) const {
    T q[4], g[3];
    integrate(*gyro, *t, turn.first, turn.last, A, bias, q);
    rotate_back(q, turn.g_from, g);
    for (int k = 0; k < 3; ++k) r[k] = T(turn.g_to[k]) - g[k];
    return true;
  }
};

// A v - angle axis, scaled: linear in A.
struct KnownTurnResidual {
  KnownAngleTurn turn;
  double weight = 1.0;
  template <class T>
  bool operator()(const T* A, T* r) const {
    for (int i = 0; i < 3; ++i) {
      T sum = T(0);
      for (int j = 0; j < 3; ++j) sum += A[3 * i + j] * turn.integral[j];
      r[i] = weight * (sum - turn.angle_rad * turn.axis[i]);
    }
    return true;
  }
};

double cost_of(const std::vector<TurnResidual>& residuals, const double* A) {
  double sum = 0;
  for (const auto& f : residuals) {
    double r[3];
    f(A, r);
    sum += r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  }
  return sum;
}

// Each turn's bias-free rate integrated over runs of kStartChunk samples (trapezoid, raw
// units): the start's grid composes them as single rotations, s theta each, instead of
// integrating every sample at every scale. Within a run a turn barely changes its axis,
// so this is the fine integration to far better than the grid's 25 % steps need.
constexpr std::size_t kStartChunk = 8;

std::vector<std::vector<Eigen::Vector3d>> coarse_increments(const Eigen::Matrix3Xd& gyro, const std::vector<double>& t,
                                                            const std::vector<PoseTurn>& turns,
                                                            const Eigen::Vector3d& b) {
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (const PoseTurn& turn : turns) {
    std::vector<Eigen::Vector3d> runs;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (std::size_t i = turn.first; i < turn.last; ++i) {
      const auto col = [&](std::size_t j) { return gyro.col(static_cast<Eigen::Index>(j)) - b; };
      sum += 0.5 * (t[i + 1] - t[i]) * (col(i) + col(i + 1));
      if ((i - turn.first + 1) % kStartChunk == 0 || i + 1 == turn.last) {
        runs.push_back(sum);
        sum.setZero();
      }
    }
    out.push_back(std::move(runs));
  }
  return out;
}

// The cost of A = s I with the turns' coarse increments: as cost_of, composed run by run.
double coarse_cost(const std::vector<std::vector<Eigen::Vector3d>>& increments, const std::vector<PoseTurn>& turns,
                   double s) {
  double sum = 0;
  for (std::size_t k = 0; k < turns.size(); ++k) {
    Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
    for (const Eigen::Vector3d& theta : increments[k]) {
      const double angle = s * theta.norm();
      if (angle > 0) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, theta / theta.norm()));
    }
    sum += (turns[k].g_to - q.conjugate() * turns[k].g_from).squaredNorm();
  }
  return sum;
}

}  // namespace

Status GyroRotationOptions::validate() const {
  if (!bias.allFinite()) return Error{"the gyroscope's bias: expected finite numbers"};
  if (bias_std && !(bias_std->allFinite() && bias_std->minCoeff() >= 0)) {
    return Error{"the bias's standard error: expected finite numbers >= 0"};
  }
  if (auto s = detail::check_iterations(max_iterations); !s) return s;
  for (std::size_t k = 0; k < known_turns.size(); ++k) {
    const KnownAngleTurn& t = known_turns[k];
    if (!t.integral.allFinite() || !std::isfinite(t.angle_rad)) {
      return Error{fmt::format("known turn {}: expected a finite integral and angle", k + 1)};
    }
    if (!(std::abs(t.axis.norm() - 1) < 1e-6)) {
      return Error{
          fmt::format("known turn {}: its axis has the length {}, expected a unit vector", k + 1, t.axis.norm())};
    }
    if (!(t.angle_std_rad > 0) || !std::isfinite(t.angle_std_rad)) {
      return Error{fmt::format("known turn {}: the angle's standard error {} rad, expected a finite number > 0", k + 1,
                               t.angle_std_rad)};
    }
  }
  return Ok{};
}

Expected<Calibration> fit_gyro_rotations(const Eigen::Matrix3Xd& gyro, const std::vector<double>& t_s,
                                         const std::vector<PoseTurn>& turns, const GyroRotationOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  if (turns.size() < 6) {
    return Error{
        fmt::format("{} turns between still poses; the gyroscope's 9 parameters need at least 6 (better 12 "
                    "or more about different axes)",
                    turns.size())};
  }
  std::vector<TurnResidual> residuals;
  for (const auto& turn : turns) residuals.push_back({&gyro, &t_s, turn, options.bias});
  // The start: the best of a grid of scales s I over 12 decades (raw counts or rad/s).
  double A[9] = {0};
  double best = INFINITY, best_scale = 1;
  const auto increments = coarse_increments(gyro, t_s, turns, options.bias);
  for (double s = 1e-8; s < 1e4; s *= 1.25) {
    const double c = coarse_cost(increments, turns, s);
    if (c < best) best = c, best_scale = s;
  }
  A[0] = A[4] = A[8] = best_scale;
  ceres::Solver::Options solver = detail::precise_solver_options(options.max_iterations, 1);
  solver.function_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  const auto solve = [&](const std::vector<KnownTurnResidual>& known) {
    ceres::Problem problem;
    for (const auto& f : residuals)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TurnResidual, 3, 9>(new TurnResidual(f)), nullptr, A);
    for (const auto& f : known) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<KnownTurnResidual, 3, 9>(new KnownTurnResidual(f)),
                               nullptr, A);
    }
    ceres::Solve(solver, &problem, &summary);
  };
  solve({});
  if (!summary.IsSolutionUsable()) return Error{"gyroscope turn fit: no usable solution: " + summary.message};
  // The known turns in the pose turns' unit: their misfit per component over the turns' end error.
  std::vector<KnownTurnResidual> known;
  const double pose_dof = 2.0 * static_cast<double>(turns.size()) - 9;
  if (!options.known_turns.empty() && pose_dof > 0) {
    const double sigma_pose = std::sqrt(2 * summary.final_cost / pose_dof);
    for (const auto& k : options.known_turns) {
      known.push_back({k, sigma_pose / std::max(k.angle_std_rad, 1e-6)});
    }
    solve(known);
    if (!summary.IsSolutionUsable()) return Error{"gyroscope turn fit: no usable solution: " + summary.message};
  }

  Calibration cal;
  cal.sensor = Sensor::gyroscope;
  cal.method = "turns";
  cal.unit = "rad/s";
  cal.reference = 0;
  cal.centered = false;
  for (int k = 0; k < 9; ++k) cal.A(k / 3, k % 3) = A[k];
  cal.b = options.bias;
  cal.b_std = options.bias_std;
  cal.intervals = turns.size();
  if (!known.empty()) cal.options["known_turns"] = fmt::format("{}", known.size());
  cal.stats.iterations = static_cast<int>(summary.iterations.size());
  cal.stats.converged = summary.termination_type == ceres::CONVERGENCE;
  const double rss = 2 * summary.final_cost;
  const double start[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  cal.stats.turn_misfit = TurnMisfit{std::sqrt(cost_of(residuals, start) / static_cast<double>(turns.size())),
                                     std::sqrt(cost_of(residuals, A) / static_cast<double>(turns.size()))};
  // Standard errors: the delete-a-turn jackknife, floored at the covariance at the optimum
  // scaled by the residual variance (2 degrees of freedom a turn: the direction's error).
  const double dof = 2.0 * static_cast<double>(turns.size()) + 3.0 * static_cast<double>(known.size()) - 9;
  if (dof > 0) {
    using Jet = ceres::Jet<double, 9>;
    Jet Aj[9], r[3];
    for (int k = 0; k < 9; ++k) Aj[k] = Jet(A[k], k);
    const std::size_t blocks = turns.size() + known.size();
    detail::SandwichCovariance sandwich(9, nullptr, static_cast<int>(blocks));
    for (std::size_t k = 0; k < residuals.size(); ++k) {
      residuals[k](Aj, r);
      for (const Jet& component : r) sandwich.add(component.a, component.v, static_cast<int>(k));
    }
    for (std::size_t k = 0; k < known.size(); ++k) {
      known[k](Aj, r);
      for (const Jet& component : r) sandwich.add(component.a, component.v, static_cast<int>(turns.size() + k));
    }
    if (const auto scaled = sandwich.scaled_inverse_information(rss / dof)) {
      const Eigen::MatrixXd& white = *scaled;
      const auto jackknife = sandwich.block_jackknife();
      const Eigen::MatrixXd C = jackknife ? detail::floor_covariance(white, *jackknife) : white;
      Eigen::Matrix3d A_std;
      for (int k = 0; k < 9; ++k) A_std(k / 3, k % 3) = std::sqrt(std::max(0.0, C(k, k)));
      cal.A_std = A_std;
      cal.options["uncertainty"] = jackknife
                                       ? fmt::format("delete-a-turn jackknife over {} turns, white-noise floor", blocks)
                                       : "white noise only (the jackknife over turns could not be formed)";
    }
  }
  if (!cal.stats.converged) cal.warnings.push_back("gyroscope turn fit: stopped before converging: " + summary.message);
  return cal;
}

}  // namespace triax
