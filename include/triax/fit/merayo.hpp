// Merayo et al. (2000), "Scalar calibration of vector magnetometers", Meas. Sci.
// Technol. 11, 120-132: the non-iterative comparison method of the paper.
//
// Fit  p1 x^2 + p2 y^2 + p3 z^2 + p4 xy + p5 xz + p6 yz + p7 x + p8 y + p9 z + p10 = 0
// by minimising |D p| subject to |p| = 1: the right singular vector of D for its
// smallest singular value. D is reduced to its 10x10 R factor block by block
// (streaming Householder QR), so the SVD stays small and memory stays flat. With
// Q the symmetric quadratic part (off-diagonals p4/2, p5/2, p6/2) and L = (p7, p8, p9):
//   c = -Q^-1 L / 2,  k = c^T Q c - p10,  U^T U = Q / k (U upper-triangular, Cholesky),
// and the calibration is b = c, A = H U. Q must be definite (the sign of p is free);
// unlike Li & Griffiths nothing forces an ellipsoid, so a non-definite Q is an error.
// Samples are centred (optionally) and scaled to unit RMS radius before the fit.
#pragma once

#include <Eigen/Core>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/samples.hpp"
#include "triax/fit/method.hpp"

namespace triax {

Expected<Calibration> fit_merayo(Sensor sensor, const Samples& x, const FitOptions& options);

}  // namespace triax
