// The compass heading error that a magnetometer calibration's remaining uncertainty
// implies. For a horizontal field the sensor may see the field along any direction u of
// its frame, and heading is the angle about the vertical, which is some direction
// perpendicular to u. A parameter error (dA, db) moves the calibrated reading by
//   dh = dA (x - b) - A db,  x - b = A^-1 H u,
// so the heading error's variance is w^T Cov(dh) w / H^2 for the vertical w. The worst
// case over u and w is the largest eigenvalue of P_u Cov(dh) P_u (P_u projects out u),
// maximised over directions u of the sphere.
#pragma once

#include <Eigen/Core>

#include "triax/core/calibration.hpp"

namespace triax {

struct HeadingErrorPrediction {
  double deg = 0.0;                                     // worst-case one-sigma heading error
  Eigen::Vector3d field = Eigen::Vector3d::UnitX();     // where: the field's direction (sensor frame)
  Eigen::Vector3d vertical = Eigen::Vector3d::UnitZ();  // and the vertical, perpendicular to it
};

// `covariance` is that of (A row by row, b). The rotation of the whole frame is not in
// it (a magnetometer alone cannot see it).
HeadingErrorPrediction predict_heading_error(const Calibration& cal, const Eigen::Matrix<double, 12, 12>& covariance);

}  // namespace triax
