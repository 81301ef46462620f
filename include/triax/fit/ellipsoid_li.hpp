// Li & Griffiths (2004), "Least squares ellipsoid specific fitting", as the paper uses
// it for the magnetometer (section 2.5).
//
// Minimise v^T S v subject to v^T C v = 1, with S the quadric scatter matrix and C the
// constraint 4J - I^2 = 1 (k = 4) that forces an ellipsoid whose shortest semi-axis is
// at least half the longest. Splitting v = (v1: the six quadratic terms, v2: the four
// others) gives C1^-1 (S11 - S12 S22^-1 S21) v1 = lambda v1 and v2 = -S22^-1 S21 v1;
// the solution is the eigenvector with v1^T C1 v1 > 0 and the smallest lambda >= 0
// (Li & Griffiths say "the positive eigenvalue"; without noise it is 0, so this is
// the robust form of their rule). Then, with the ellipsoid (x - c)^T M (x - c) = C of
// model/ellipsoid.hpp,  b = c  and  A = (H / sqrt(C)) M^(1/2)  (symmetric).
// The samples are scaled to unit RMS radius first: the fit is invariant to that,
// only its conditioning changes. It is not invariant to translation, hence centring.
#pragma once

#include <Eigen/Core>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/samples.hpp"
#include "triax/fit/method.hpp"
#include "triax/fit/quadric_scatter.hpp"
#include "triax/model/ellipsoid.hpp"

namespace triax {

// The ellipsoid alone, from the streaming accumulator.
Expected<model::Ellipsoid> fit_li_ellipsoid(const QuadricScatter& scatter, bool center);

// The calibration from the accumulated samples (its norm figures left at 0).
Expected<Calibration> li_calibration(Sensor sensor, const QuadricScatter& scatter, const FitOptions& options);

// The calibration of `sensor` from its samples (one per column).
Expected<Calibration> fit_li(Sensor sensor, const Samples& x, const FitOptions& options);

// Checks shared by the ellipsoid methods: enough samples, real motion, not planar.
Status check_ellipsoid_samples(const QuadricScatter& scatter);

}  // namespace triax
