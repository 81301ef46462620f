#include "triax/fit/merayo.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>

#include "triax/fit/ellipsoid_li.hpp"
#include "triax/model/ellipsoid.hpp"
#include "triax/quality/residuals.hpp"

namespace triax {

Expected<Calibration> fit_merayo(Sensor sensor, const Samples& x, const FitOptions& options) {
  if (auto valid = options.validate(); !valid) return valid.error();
  QuadricScatter scatter;  // for the shared sample checks and the mean
  scatter.add(x);
  if (auto s = check_ellipsoid_samples(scatter); !s) return s.error();
  const Eigen::Vector3d origin = options.center ? scatter.mean() : Eigen::Vector3d::Zero();
  const double scale = scatter.rms_radius(origin);

  // Streaming QR: R of [R; D_block] replaces R, block after block.
  constexpr Eigen::Index kBlock = 4096;
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, 10>;
  Eigen::Matrix<double, 10, 10> R = Eigen::Matrix<double, 10, 10>::Zero();
  RowMatrix stack(kBlock + 10, 10);
  for (Eigen::Index first = 0; first < x.cols(); first += kBlock) {
    const Eigen::Index m = std::min(kBlock, x.cols() - first);
    stack.resize(m + 10, 10);
    stack.topRows(10) = R;
    for (Eigen::Index t = 0; t < m; ++t) {
      const Eigen::Vector3d u = (x.col(first + t) - origin) / scale;
      stack.row(10 + t) << u.x() * u.x(), u.y() * u.y(), u.z() * u.z(), u.x() * u.y(), u.x() * u.z(), u.y() * u.z(),
          u.x(), u.y(), u.z(), 1.0;
    }
    const Eigen::HouseholderQR<RowMatrix> qr(stack);
    R = qr.matrixQR().topRows(10).triangularView<Eigen::Upper>();
  }
  const Eigen::JacobiSVD<Eigen::Matrix<double, 10, 10>> svd(R, Eigen::ComputeFullV);
  const Eigen::Matrix<double, 10, 1> p = svd.matrixV().col(9);

  Eigen::Matrix3d Q;
  Q << p[0], p[3] / 2, p[4] / 2, p[3] / 2, p[1], p[5] / 2, p[4] / 2, p[5] / 2, p[2];
  // Q x.x + L.x + p10 = 0 is the quadric of model/ellipsoid.hpp with n = L / 2.
  auto unit = model::ellipsoid_from_quadric(Q, Eigen::Vector3d(p[6], p[7], p[8]) / 2, p[9]);
  if (!unit) return unit.error().prefixed("merayo: ");
  model::Ellipsoid e = *unit;
  e.centre = origin + scale * unit->centre;
  e.M = unit->M / (scale * scale);

  Calibration cal =
      new_calibration(sensor, "merayo", options, options.reference > 0 ? options.reference : e.mean_radius());
  cal.b = e.centre;
  cal.A = cal.reference * model::upper_cholesky(e.unit_metric());
  cal.samples = static_cast<std::size_t>(x.cols());
  const Eigen::VectorXd sv = svd.singularValues();
  cal.stats.condition = sv[8] > 0 ? sv[0] / sv[8] : 0.0;
  cal.stats.norm_rms_before = norm_rms(x, cal.reference);
  cal.stats.norm_rms_after = norm_rms(x, cal);
  return cal;
}

}  // namespace triax
