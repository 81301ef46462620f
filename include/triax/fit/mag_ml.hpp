// Maximum-likelihood (geometric) refinement of an ellipsoid calibration.
//
// The noise is in the raw readings, so the likelihood is maximised by the distance in raw
// units from h_i to the ellipsoid |A (x - b)| = H along the ray from its centre:
//   sum_i rho( |h_i - b| (1 - H / |A (h_i - b)|) ).
// The calibrated residual |A (h - b)| - H would weigh each sample by |A u|, which pulls
// A smaller where the samples crowd: on a hemisphere that biased the centre by 2.5
// standard errors, not shrinking with N (a test keeps it honest).
//
// Over b (3) and A in one of three models, as MATLAB's magcal offers them:
//   hard      A = s I            (1): offset only, the field's size in s
//   diagonal  A = diag(a)        (3): offset and per-axis scale
//   full      A upper-triangular (6): soft iron too; the sensor x axis defines the frame
//                                     and y lies in its x-y plane (only A^T A is observable)
// with H fixed (the given field, or the start's estimate: A and H are not separable).
// rho is the square, or a Huber or Cauchy loss whose scale comes from the start's raw
// residual spread. Solved from the algebraic fit by Levenberg-Marquardt over one dense
// Jacobian with analytic rows (fit/dense_lm.hpp: Ceres' algorithm, without its residual
// block per sample). The covariance is the
// M-estimator's sandwich B^-1 M B^-1 (B = sum psi'(r) g g^T, M = sum psi(r)^2 g g^T with g
// the residual's gradient): honest for the square and the robust losses alike, while the
// residuals are independent. Given each sample's time block, the covariance reported is the
// delete-a-block jackknife's where that is larger (correlated residuals, model error), with
// the sandwich as its floor (see fit/sandwich_covariance.hpp); the sandwich is kept beside it
// and alone judges whether the samples determine the model.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/mag_model.hpp"
#include "triax/core/samples.hpp"
#include "triax/model/upper_triangular.hpp"

namespace triax {

// The number of parameters of A in the model (1, 3, 6); planar is no model of this fit (0).
int matrix_parameters(MagModel model);

struct MlOptions {
  MagModel model = MagModel::full;
  RobustLoss loss = RobustLoss::none;
  double loss_scale = 0.0;  // raw units; 0: 3x the start's robust residual spread
  int max_iterations = 100;
  // Relative cost change at which the solver stops; 1e-12 is far below any standard
  // error. Model selection compares costs with a looser one first.
  double tolerance = 1e-12;

  // A finite loss scale >= 0, at least one iteration, a tolerance in (0, 1); the planar
  // model is fitted by fit_planar, not here.
  Status validate() const;
};

// The covariance of (A row by row, b): 12 x 12.
using Covariance12 = Eigen::Matrix<double, 12, 12>;

struct MlFit {
  Calibration calibration;  // A, b, A_std, b_std (honest: the covariance's), norm RMS
  MagModel model = MagModel::full;
  double cost = 0.0;                                     // sum rho(r^2) / 2 at the optimum
  double sigma = 0.0;                                    // 1.4826 x the median absolute residual (raw units)
  double loss_scale = 0.0;                               // 0 without a robust loss
  std::size_t downweighted = 0;                          // samples with |r| beyond the loss scale
  Covariance12 covariance = Covariance12::Zero();        // honest: jackknife over blocks, white floor
  Covariance12 covariance_white = Covariance12::Zero();  // the sandwich: independent residuals
  int jackknife_blocks = 0;                              // blocks the jackknife used (0: none)
  // Whether the samples pin down every parameter of the model, and if not why.
  bool determined = true;
  std::string undetermined;
};

// `start` gives b, the shape of A and H (its reference). `block`: each sample's time block
// (0 .. G - 1, contiguous stretches of the recording) for the jackknife; empty: none.
Expected<MlFit> fit_ml(const Samples& x, const Calibration& start, const MlOptions& options,
                       std::span<const int> block = {});
// fit_ml's calibration alone.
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
