// Accelerometer calibration from arbitrary still poses: minimise over all still samples
//   sum_i ( |A (a_i - b)| - g )^2
// with Ceres (Levenberg-Marquardt, automatic derivatives), started from the Li &
// Griffiths ellipsoid of the same samples. Only A^T A is observable: A is fixed
// upper-triangular, so the sensor x axis defines the frame and the sensor y axis lies
// in its x-y plane. Needs at least 9 poses spread over the sphere.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/fit/method.hpp"
#include "triax/model/upper_triangular.hpp"
#include "triax/static/pose_axes.hpp"
#include "triax/static/static_detector.hpp"

namespace triax {

inline constexpr std::size_t kMinNormPoses = 9;

// The residual of one sample; shared by the solver and by the tests.
struct NormResidual {
  Eigen::Vector3d a;
  double g;
  template <class T>
  bool operator()(const T* upper, const T* b, T* r) const {
    T y[3];
    model::upper_times(upper, T(a[0]) - b[0], T(a[1]) - b[1], T(a[2]) - b[2], y);
    using std::sqrt;
    r[0] = sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]) - T(g);
    return true;
  }
};

// Smallest eigenvalue of the mean outer product of the poses' unit directions about
// `centre`: 1/3 for poses spread evenly, 0 when they all lie in a plane.
double pose_spread(const std::vector<Eigen::Vector3d>& means, const Eigen::Vector3d& centre);

Expected<Calibration> fit_accel_norm(const Eigen::Matrix3Xd& acc, const std::vector<StaticInterval>& intervals,
                                     const FitOptions& options);

}  // namespace triax
