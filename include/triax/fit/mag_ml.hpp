// Maximum-likelihood (geometric) refinement of an ellipsoid calibration.
//
// The noise is in the raw readings, so the likelihood is maximised by the distance in raw
// units from h_i to the ellipsoid |A (x - b)| = H along the ray from its centre:
//   sum_i rho( |h_i - b| (1 - H / |A (h_i - b)|) ).
// The calibrated residual |A (h - b)| - H would weigh each sample by |A u|, which pulls
// A smaller where the samples crowd: on a hemisphere that biased the centre by 2.5
// standard errors, not shrinking with N (a test keeps it honest).
// over A (upper-triangular: the sensor x axis defines the frame, y lies in the x-y
// plane; 6 parameters) and b (3), with H fixed (the given field, or the start's
// estimate: A and H are not separable). rho is the square, or a Huber or Cauchy loss
// whose scale comes from the start's residual spread, for outliers. Solved by Ceres
// from the algebraic fit; standard errors from ceres::Covariance scaled by the
// residual variance. Unlike the algebraic fits it is not biased by partial coverage.
#pragma once

#include <string_view>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/samples.hpp"
#include "triax/model/upper_triangular.hpp"

namespace triax {

enum class RobustLoss { none, huber, cauchy };
std::string_view to_string(RobustLoss loss);

struct MlOptions {
  RobustLoss loss = RobustLoss::none;
  double loss_scale = 0.0;  // in field units; 0: 2x the start's robust residual spread
  int max_iterations = 100;
};

// `start` gives b, the scale of A and H (its reference).
Expected<Calibration> refine_ml(const Samples& x, const Calibration& start, const MlOptions& options);

// The raw-space residual |h - b| (1 - H / |A (h - b)|) for A upper-triangular, shared by
// the solver and the tests (equal to |A (h - b)| - H where A is a rotation).
struct GeometricResidual {
  Eigen::Vector3d h;
  double field;
  template <class T>
  bool operator()(const T* upper, const T* b, T* r) const {
    const T x0 = T(h[0]) - b[0], x1 = T(h[1]) - b[1], x2 = T(h[2]) - b[2];
    T y[3];
    model::upper_times(upper, x0, x1, x2, y);
    using std::sqrt;
    const T calibrated = sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
    r[0] = sqrt(x0 * x0 + x1 * x1 + x2 * x2) * (T(1) - T(field) / calibrated);
    return true;
  }
};

}  // namespace triax
