// Frosio, Pedersini, Borghese (2009), "Autocalibration of MEMS accelerometers",
// IEEE Trans. Instrum. Meas. 58(6): the iterative comparison method of the paper.
//
// With v = S a + o and |a| = g at rest, minimise
//   F = sum_i ((v_i - o)^T P (v_i - o) - g^2)^2,   P = S^-T S^-1 (9 parameters),
// by plain Gauss-Newton started from the nominal guess P = I, o = 0 (or o = the mean,
// when centring), as the paper compares it. That start is far from the answer when
// the offset is large, and then Gauss-Newton may not converge: this is reported as an
// error, never returned as a calibration. On success A is the upper-triangular
// Cholesky factor of P (A^T A = P) and b = o. The samples are divided by g first.
// Hand-written on purpose: the method *is* this Gauss-Newton iteration.
#pragma once

#include <Eigen/Core>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/samples.hpp"
#include "triax/fit/method.hpp"

namespace triax {

// options.reference must be > 0 (gravity, or the field from --field or li).
Expected<Calibration> fit_frosio(Sensor sensor, const Samples& x, const FitOptions& options);

}  // namespace triax
