// A upper-triangular, stored as its six entries (a00, a01, a02, a11, a12, a22): the
// parameterisation of the scalar fits, where only A^T A is observable and the sensor x
// axis defines the frame. Templated so Ceres' Jets pass through.
#pragma once

namespace triax::model {

template <class T>
void upper_times(const T* upper, const T& x0, const T& x1, const T& x2, T* y) {
  y[0] = upper[0] * x0 + upper[1] * x1 + upper[2] * x2;
  y[1] = upper[3] * x1 + upper[4] * x2;
  y[2] = upper[5] * x2;
}

}  // namespace triax::model
