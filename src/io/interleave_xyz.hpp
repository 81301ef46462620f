// A reader's x, y and z columns into the column-major 3 x N layout of Samples (x, y, z of
// row 0, then of row 1, ...), for the text and npy readers' blocks alike. Internal header.
#pragma once

#include <cstddef>

namespace triax::io::detail {

inline void interleave_xyz(const double* x, const double* y, const double* z, std::size_t rows, double* out) {
  for (std::size_t i = 0; i < rows; ++i) {
    out[3 * i] = x[i];
    out[3 * i + 1] = y[i];
    out[3 * i + 2] = z[i];
  }
}

}  // namespace triax::io::detail
