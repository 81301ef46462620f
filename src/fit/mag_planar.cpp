#include "triax/fit/mag_planar.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>

#include "option_checks.hpp"
#include "robust_sigma.hpp"
#include "sandwich_covariance.hpp"
#include "upper_triangular_fit.hpp"

namespace triax {
namespace {

// p = (S00, S01, S11, c0, c1): the raw-space distance of q from the ellipse along the ray
// from its centre.
struct PlanarResidual {
  Eigen::Vector2d q;
  double radius;
  template <class T>
  bool operator()(const T* p, T* r) const {
    using std::sqrt;
    const T d0 = T(q[0]) - p[3], d1 = T(q[1]) - p[4];
    const T y0 = p[0] * d0 + p[1] * d1, y1 = p[2] * d1;
    r[0] = sqrt(d0 * d0 + d1 * d1) * (T(1) - T(radius) / sqrt(y0 * y0 + y1 * y1));
    return true;
  }
};

// The plane of the turn: its normal n (towards the sensor axis it is closest to) and u, v.
struct Plane {
  Eigen::Vector3d centroid, u, v, n;
  double spread_across = 0, spread_along = 0;  // RMS distances across and within
};

Plane plane_of(const Samples& x) {
  Plane p;
  p.centroid = x.rowwise().mean();
  const Eigen::Matrix3Xd d = x.colwise() - p.centroid;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(d * d.transpose() / static_cast<double>(x.cols()));
  p.n = eig.eigenvectors().col(0);
  int closest = 0;
  p.n.cwiseAbs().maxCoeff(&closest);
  if (p.n[closest] < 0) p.n = -p.n;
  // u along the sensor's x axis seen in the plane (its y axis for a turn about x), so
  // that heading 0 is where the sensor's x axis points.
  const Eigen::Vector3d axis = Eigen::Vector3d::Unit(std::abs(p.n[0]) < 0.7 ? 0 : 1);
  p.u = (axis - axis.dot(p.n) * p.n).normalized();
  p.v = p.n.cross(p.u);
  p.spread_across = std::sqrt(std::max(0.0, eig.eigenvalues()[0]));
  p.spread_along = std::sqrt(std::max(0.0, eig.eigenvalues()[1] + eig.eigenvalues()[2]));
  return p;
}

// The algebraic start: the conic a q0^2 + b q0 q1 + c q1^2 + d q0 + e q1 = 1 through the
// centred samples (the centroid is inside the ellipse), as S0, c with |S0 (q - c)| = 1.
Expected<std::pair<Eigen::Matrix2d, Eigen::Vector2d>> conic_start(const Eigen::Matrix2Xd& q) {
  const double scale = q.colwise().norm().mean();
  Eigen::MatrixXd D(q.cols(), 5);
  for (Eigen::Index i = 0; i < q.cols(); ++i) {
    const double a = q(0, i) / scale, b = q(1, i) / scale;
    D.row(i) << a * a, a * b, b * b, a, b;
  }
  const Eigen::VectorXd t = D.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(q.cols()));
  Eigen::Matrix2d M;
  M << t[0], t[1] / 2, t[1] / 2, t[2];
  const Eigen::Vector2d g(t[3], t[4]);
  if (!(M.determinant() > 0) || !(M(0, 0) > 0)) {
    return Error{"the samples do not lie on an ellipse in their plane"};
  }
  const Eigen::Vector2d c = -0.5 * M.inverse() * g;
  const double k = 1 + c.dot(M * c);
  if (!(k > 0)) return Error{"the samples do not lie on an ellipse in their plane"};
  const Eigen::Matrix2d E = M / k;
  Eigen::Matrix2d S = Eigen::Matrix2d::Zero();
  S(0, 0) = std::sqrt(E(0, 0));
  S(0, 1) = E(0, 1) / S(0, 0);
  S(1, 1) = std::sqrt(E(1, 1) - S(0, 1) * S(0, 1));
  return std::pair{Eigen::Matrix2d(S / scale), Eigen::Vector2d(c * scale)};
}

// The indices of the values within 5 robust sigmas of their median (all of them when the
// spread is zero).
std::vector<Eigen::Index> inliers(const Eigen::VectorXd& values) {
  std::vector<double> v(values.data(), values.data() + values.size());
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  const double median = v[v.size() / 2];
  for (Eigen::Index i = 0; i < values.size(); ++i) v[static_cast<std::size_t>(i)] = values[i] - median;
  const double limit = 5 * detail::robust_sigma(v);
  std::vector<Eigen::Index> kept;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (!(limit > 0) || std::abs(values[i] - median) <= limit) kept.push_back(i);
  }
  return kept;
}

double heading_of(const double* p, const Eigen::Vector2d& q) {
  const double d0 = q[0] - p[3], d1 = q[1] - p[4];
  return std::atan2(p[2] * d1, p[0] * d0 + p[1] * d1);
}

int sector_of(double heading) {
  const double turn = heading / (2 * M_PI);
  return std::clamp(static_cast<int>(std::floor((turn - std::floor(turn)) * kHeadingSectors)), 0, kHeadingSectors - 1);
}

// The turn's coverage: the sectors of calibrated heading with samples, and the empty arcs,
// longest first ("heading 90-180 deg").
void describe_turn_coverage(const double* p, const Eigen::Matrix2Xd& q, PlanarFit& fit) {
  std::array<bool, kHeadingSectors> covered{};
  for (Eigen::Index i = 0; i < q.cols(); ++i)
    covered[static_cast<std::size_t>(sector_of(heading_of(p, q.col(i))))] = true;
  fit.covered_sectors = static_cast<int>(std::count(covered.begin(), covered.end(), true));
  std::vector<std::pair<int, int>> arcs;  // (first sector, length) of each empty run
  for (int k = 0; k < kHeadingSectors; ++k) {
    if (covered[static_cast<std::size_t>(k)] ||
        !covered[static_cast<std::size_t>((k + kHeadingSectors - 1) % kHeadingSectors)]) {
      continue;
    }
    int length = 0;
    while (length < kHeadingSectors && !covered[static_cast<std::size_t>((k + length) % kHeadingSectors)]) ++length;
    arcs.emplace_back(k, length);
  }
  std::stable_sort(arcs.begin(), arcs.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  for (const auto& [first, length] : arcs) {
    fit.missing.push_back(fmt::format("heading {}-{} deg", first * 10, (first + length) * 10 % 360));
  }
}

// The worst heading error over the turn that the covariance C of the five parameters implies.
double worst_heading_error_deg(const double* p, double R, const Eigen::Matrix2d& S,
                               const Eigen::Matrix<double, 5, 5>& C) {
  using Jet = ceres::Jet<double, 5>;
  Jet pj[5];
  for (int k = 0; k < 5; ++k) pj[k] = Jet(p[k], k);
  double worst = 0.0;
  const Eigen::Matrix2d S_inv = S.inverse();
  for (int deg = 0; deg < 360; ++deg) {
    const double t = deg * M_PI / 180;
    const Eigen::Vector2d at = Eigen::Vector2d(p[3], p[4]) + S_inv * (R * Eigen::Vector2d(std::cos(t), std::sin(t)));
    Jet y0 = pj[0] * (at[0] - pj[3]) + pj[1] * (at[1] - pj[4]), y1 = pj[2] * (at[1] - pj[4]);
    const Jet heading = atan2(y1, y0);
    const Eigen::Matrix<double, 5, 1> g = heading.v;
    worst = std::max(worst, std::sqrt(std::max(0.0, g.dot(C * g))) * 180 / M_PI);
  }
  return worst;
}

}  // namespace

int heading_sector(const Eigen::Vector3d& x_hat) { return sector_of(std::atan2(x_hat[1], x_hat[0])); }

Status PlanarOptions::validate() const {
  if (auto s = detail::check_loss_scale(loss_scale, "3 robust sigmas of the start's residual"); !s) return s;
  if (auto s = detail::check_iterations(max_iterations); !s) return s;
  if (!(max_axis_ratio >= 1)) {
    return Error{fmt::format("largest axis ratio {}: expected >= 1 (infinity: never refused)", max_axis_ratio)};
  }
  if (!(max_tilt_spread > 0)) {
    return Error{fmt::format("largest tilt spread {}: expected > 0 (infinity: never refused)", max_tilt_spread)};
  }
  return Ok{};
}

namespace {

// The samples seen in their plane: those kept, each one's time block (none where the
// caller gave no blocks), the plane, its axes U = [u v] and the kept samples' coordinates in it.
struct PlaneSamples {
  Eigen::Matrix3Xd in;
  std::vector<int> blocks;
  Plane plane;
  Eigen::Matrix<double, 3, 2> U;
  Eigen::Matrix2Xd q;

  void keep(const std::vector<Eigen::Index>& kept) {
    in = in(Eigen::all, kept).eval();
    if (q.cols() > 0) q = q(Eigen::all, kept).eval();
    if (blocks.empty()) return;
    std::vector<int> next;
    for (Eigen::Index i : kept) next.push_back(blocks[static_cast<std::size_t>(i)]);
    blocks = std::move(next);
  }
};

// 1. The plane, refitted without the samples beyond 5 robust sigmas across it (spikes).
Expected<PlaneSamples> samples_in_plane(const Samples& x, std::span<const int> block) {
  PlaneSamples s;
  s.in = x;
  s.blocks.assign(block.begin(), block.end());
  s.plane = plane_of(s.in);
  if (!(s.plane.spread_along > 0)) return Error{"planar: the samples do not change: the sensor was not turned"};
  for (int pass = 0; pass < 3; ++pass) {
    const Eigen::VectorXd across = (s.in.colwise() - s.plane.centroid).transpose() * s.plane.n;
    const auto kept = inliers(across);
    if (kept.size() == static_cast<std::size_t>(s.in.cols())) break;
    s.keep(kept);
    s.plane = plane_of(s.in);
  }
  s.U << s.plane.u, s.plane.v;
  s.q = s.U.transpose() * (s.in.colwise() - s.plane.centroid);
  return s;
}

// 2. The ellipse's geometric fit of the five parameters p (S's three, the centre's two) from
// the algebraic start, refitted once without the samples beyond 5 robust sigmas of its
// residual; the loss it used is kept for the covariance.
struct EllipseSolve {
  std::unique_ptr<ceres::LossFunction> loss;
  ceres::Solver::Summary summary;
};
Expected<EllipseSolve> solve_ellipse(PlaneSamples& s, double R, double* p, const PlanarOptions& options,
                                     PlanarFit& fit) {
  const auto residuals = [&] {
    Eigen::VectorXd r(s.q.cols());
    for (Eigen::Index i = 0; i < s.q.cols(); ++i) PlanarResidual{s.q.col(i), R}(p, &r[i]);
    return r;
  };
  EllipseSolve out;
  for (int pass = 0; pass < 2; ++pass) {
    if (options.loss != RobustLoss::none) {
      fit.loss_scale = options.loss_scale > 0 ? options.loss_scale : 3.0 * detail::robust_sigma(residuals());
      if (!(fit.loss_scale > 0)) fit.loss_scale = 1e-9 * R;
    }
    out.loss.reset();
    if (options.loss == RobustLoss::huber) out.loss = std::make_unique<ceres::HuberLoss>(fit.loss_scale);
    if (options.loss == RobustLoss::cauchy) out.loss = std::make_unique<ceres::CauchyLoss>(fit.loss_scale);
    ceres::Problem::Options po;
    po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(po);
    for (Eigen::Index i = 0; i < s.q.cols(); ++i) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PlanarResidual, 1, 5>(new PlanarResidual{s.q.col(i), R}),
                               out.loss.get(), p);
    }
    ceres::Solve(detail::precise_solver_options(options.max_iterations, 1), &problem, &out.summary);
    if (!out.summary.IsSolutionUsable()) {
      return Error{"planar: the solver found no usable solution: " + out.summary.message};
    }
    if (pass == 1) break;
    const auto kept = inliers(residuals());
    if (kept.size() == static_cast<std::size_t>(s.q.cols())) break;
    s.keep(kept);
  }
  // A row of S may come out negative (the residual cannot tell): flipped back, so that the
  // headings turn the sensor's way.
  if (p[0] < 0) p[0] = -p[0], p[1] = -p[1];
  if (p[2] < 0) p[2] = -p[2];
  return out;
}

// 3. The sandwich covariance of the five, as in fit/mag_ml: the white-noise figure (what the
// samples can determine) and the one reported, the jackknife's over time blocks where larger
// (fit/sandwich_covariance.hpp). Empty where the information is not well conditioned.
struct EllipseCovariance {
  Eigen::Matrix<double, 5, 5> white, reported;
};
std::optional<EllipseCovariance> ellipse_covariance(const PlaneSamples& s, double R, const double* p,
                                                    const ceres::LossFunction* loss, PlanarFit& fit) {
  using Jet = ceres::Jet<double, 5>;
  Jet pj[5], r;
  for (int k = 0; k < 5; ++k) pj[k] = Jet(p[k], k);
  const int block_count = s.blocks.empty() ? 0 : *std::max_element(s.blocks.begin(), s.blocks.end()) + 1;
  detail::SandwichCovariance sandwich(5, loss, block_count);
  std::vector<double> res;
  for (Eigen::Index i = 0; i < s.q.cols(); ++i) {
    PlanarResidual{s.q.col(i), R}(pj, &r);
    sandwich.add(r.a, r.v, block_count ? s.blocks[static_cast<std::size_t>(i)] : -1);
    res.push_back(r.a);
    if (loss && std::abs(r.a) > fit.loss_scale) ++fit.downweighted;
  }
  fit.sigma = detail::robust_sigma(res);
  if (sandwich.undetermined()) return std::nullopt;
  EllipseCovariance out{sandwich.covariance(), sandwich.covariance()};
  if (const auto jackknife = sandwich.block_jackknife()) {
    out.reported = detail::floor_covariance(out.white, *jackknife);
    fit.jackknife_blocks = block_count;
  }
  fit.white_to_honest = std::sqrt(
      (out.reported.diagonal().tail<2>().array() / out.white.diagonal().tail<2>().array().max(1e-300)).maxCoeff());
  return out;
}

// 5. The common form x_hat = A (x_m - b) and its standard errors: those of S and c, and the
// plane's tilt, which turns the rows of A and the offset towards n (first order; the tilt's
// small turn of u within the plane, in proportion to u's own tilt from the sensor's x, is
// left out).
void common_form(const PlaneSamples& s, const double* p, double R, const Eigen::Matrix<double, 5, 5>& C,
                 const ceres::Solver::Summary& summary, PlanarFit& fit) {
  const Plane& plane = s.plane;
  const double scale = std::sqrt(std::abs(p[0] * p[2]));
  Calibration& cal = fit.calibration;
  cal.sensor = Sensor::magnetometer;
  cal.method = "planar";
  cal.A.row(0) = p[0] * plane.u.transpose() + p[1] * plane.v.transpose();
  cal.A.row(1) = p[2] * plane.v.transpose();
  cal.A.row(2) = scale * plane.n.transpose();
  cal.b = plane.centroid + s.U * Eigen::Vector2d(p[3], p[4]);
  cal.reference = R;
  cal.reference_estimated = true;
  cal.unit = "input units";
  cal.stats.iterations = static_cast<int>(summary.iterations.size());
  cal.stats.converged = summary.termination_type == ceres::CONVERGENCE;
  if (!cal.stats.converged) cal.warnings.push_back("planar: the solver stopped before converging: " + summary.message);
  const double n_samples = static_cast<double>(s.in.cols());
  const double var_across = (plane.n.transpose() * (s.in.colwise() - plane.centroid)).squaredNorm() / (n_samples - 1);
  // The total-least-squares plane's tilt (t_u, t_v) of n towards u and v.
  const Eigen::Matrix2d tilt = var_across * (s.q * s.q.transpose()).inverse();
  const auto along_tilt = [&](double a, double b) {  // var(a t_u + b t_v)
    return a * a * tilt(0, 0) + b * b * tilt(1, 1) + 2 * a * b * tilt(0, 1);
  };
  const Eigen::Vector2d ds(p[2] / (2 * scale), p[0] / (2 * scale));  // d scale / d (S00, S11)
  const double var_s = ds[0] * ds[0] * C(0, 0) + ds[1] * ds[1] * C(2, 2) + 2 * ds[0] * ds[1] * C(0, 2);
  Eigen::Matrix3d A_var;
  for (int k = 0; k < 3; ++k) {
    const double uk = plane.u[k], vk = plane.v[k], nk = plane.n[k];
    A_var(0, k) = uk * uk * C(0, 0) + vk * vk * C(1, 1) + 2 * uk * vk * C(0, 1) + nk * nk * along_tilt(p[0], p[1]);
    A_var(1, k) = vk * vk * C(2, 2) + nk * nk * along_tilt(0, p[2]);
    A_var(2, k) = nk * nk * var_s + scale * scale * along_tilt(uk, vk);
  }
  cal.A_std = A_var.cwiseMax(0.0).cwiseSqrt();
  const Eigen::Matrix3d b_cov = s.U * C.bottomRightCorner<2, 2>() * s.U.transpose() +
                                (var_across / n_samples + along_tilt(p[3], p[4])) * plane.n * plane.n.transpose();
  cal.b_std = b_cov.diagonal().cwiseMax(0.0).cwiseSqrt();
  fit.axis = plane.n;
  fit.tilt_spread = plane.spread_across / R;
}

}  // namespace

Expected<PlanarFit> fit_planar(const Samples& x, const PlanarOptions& options, std::span<const int> block) {
  if (auto valid = options.validate(); !valid) return valid.error();
  if (!block.empty() && block.size() != static_cast<std::size_t>(x.cols())) {
    return Error{fmt::format("planar: {} block labels for {} samples", block.size(), x.cols())};
  }
  if (x.cols() < 20) {
    return Error{fmt::format("planar: only {} samples; a turn needs hundreds all the way round", x.cols())};
  }
  auto in_plane = samples_in_plane(x, block);
  if (!in_plane) return in_plane.error();
  PlaneSamples& s = *in_plane;

  // 2. The ellipse: the algebraic start, then the geometric fit.
  auto start = conic_start(s.q);
  if (!start) return start.error().prefixed("planar: ");
  // det S = 1: R is the geometric mean of the semi-axes.
  const double R = 1 / std::sqrt(start->first.determinant());
  double p[5] = {start->first(0, 0) * R, start->first(0, 1) * R, start->first(1, 1) * R, start->second[0],
                 start->second[1]};
  // Far from a plane the samples are no turn about one axis: tilts of tens of degrees
  // (the headings would err by as much or more), or turns every way.
  if (s.plane.spread_across > options.max_tilt_spread * R) {
    return (Message{} << fmt::format("planar: the samples stray from a plane by {:.0f} % of the turn's radius "
                                     "(RMS): this is not a turn about one axis (tilted by tens of degrees, or "
                                     "turned every way): use the full model (",
                                     100 * s.plane.spread_across / R)
                      << mention("MagCalibratorOptions::model", "auto") << ")")
        .error(ErrorCode::not_determined);
  }
  PlanarFit fit;
  auto solved = solve_ellipse(s, R, p, options, fit);
  if (!solved) return solved.error();
  fit.screened = static_cast<std::size_t>(x.cols() - s.in.cols());

  // 3. Its errors, and 4. whether the samples determine it: a well-conditioned information,
  // and standard errors under 2 % of the scale or the radius (as fit/mag_ml asks), judged
  // from the white-noise figure; a sound sensor's axis ratio.
  const auto covariance = ellipse_covariance(s, R, p, solved->loss.get(), fit);
  describe_turn_coverage(p, s.q, fit);
  const auto coverage_text = [&] {
    std::string text = fmt::format("the turn covers {} of {} sectors of 10 deg", fit.covered_sectors, kHeadingSectors);
    for (std::size_t k = 0; k < fit.missing.size() && k < 3; ++k) text += (k ? ", " : "; none at ") + fit.missing[k];
    return text;
  };
  if (!covariance) {
    return Error{
        fmt::format("planar: the samples do not determine the ellipse of the turn; {}: turn it all the way "
                    "round",
                    coverage_text())};
  }
  const double scale = std::sqrt(std::abs(p[0] * p[2]));
  static const char* names[5] = {"S(0,0)", "S(0,1)", "S(1,1)", "the centre's u", "the centre's v"};
  for (int k = 0; k < 5; ++k) {
    const double relative = std::sqrt(std::max(0.0, covariance->white(k, k))) / (k < 3 ? scale : R);
    if (relative > 0.02) {
      return Error{
          fmt::format("planar: the samples barely determine {} (standard error {:.1f} % of {}); {}: turn "
                      "it all the way round",
                      names[k], 100 * relative, k < 3 ? "the scale" : "the radius", coverage_text())};
    }
  }
  Eigen::Matrix2d S;
  S << p[0], p[1], 0, p[2];
  fit.axis_ratio = [&] {
    Eigen::JacobiSVD<Eigen::Matrix2d> svd(S);
    return svd.singularValues()[0] / svd.singularValues()[1];
  }();
  if (fit.axis_ratio > options.max_axis_ratio) {
    return Error{
        fmt::format("planar: the ellipse's axes differ {:.2f}-fold, more than the {:.2f} of a sound "
                    "sensor: a magnet or iron too close?",
                    fit.axis_ratio, options.max_axis_ratio)};
  }

  // 5. The common form, and its standard errors.
  common_form(s, p, R, covariance->reported, solved->summary, fit);
  fit.heading_error_deg = worst_heading_error_deg(p, R, S, covariance->reported);
  return fit;
}

}  // namespace triax
