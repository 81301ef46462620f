// The magnetometer from turns about one axis only (a table, a ground vehicle): the
// "fixed vertical axis" calibration.
//
// Turned about one axis n, the field seen by the sensor keeps a constant component along
// n and turns the rest, the horizontal field, through a circle; the raw samples lie on an
// ellipse in a plane. Its offset along n cannot be told from the field's vertical part,
// nor the scale along n from anything, so only the plane is calibrated. With the plane's
// axes u (the sensor's x axis projected onto the plane; its y axis when n is close to x),
// v = n x u, n signed towards the sensor axis it is closest to, and
// the samples' centroid m, q = [u v]^T (h - m) is fitted by
//     |S (q - c)| = R       S 2 x 2 upper-triangular, det S = 1 at the start,
// R the horizontal field's radius in raw units (S and R are not separable: R is fixed from
// the algebraic start). The residual is the raw-space distance along the ray from c,
// |q - c| (1 - R / |S (q - c)|), as in fit/mag_ml, with the same robust losses and
// sandwich covariance; samples beyond 5 robust sigmas across the plane, then off the
// ellipse, are screened out first (spikes). The result in the common form x_hat = A (h - b):
//     A = [ S [u v]^T ; s n^T ]   (s = sqrt(det S): the mean in-plane scale)
//     b = m + [u v] c
// so x_hat's first two components are the horizontal field, on a circle of radius R, and
// its third is the (scaled) distance from the turn's plane: zero while the sensor stays as
// level as it was. Headings from (x_hat_0, x_hat_1) hold while it does; there is no tilt
// compensation.
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/expected.hpp"
#include "triax/core/samples.hpp"
#include "triax/fit/mag_ml.hpp"

namespace triax {

// The turn's coverage is counted in sectors of 10 degrees of calibrated heading,
// atan2(x_hat_1, x_hat_0); heading_sector gives x_hat's, 0 .. kHeadingSectors - 1.
inline constexpr int kHeadingSectors = 36;
int heading_sector(const Eigen::Vector3d& x_hat);

struct PlanarOptions {
  RobustLoss loss = RobustLoss::huber;
  double loss_scale = 0.0;  // raw units; 0: 3 robust sigmas of the start's residual
  int max_iterations = 100;
  double max_axis_ratio = 2.25;  // of the ellipse: beyond it the fit is refused (infinity: never)
  // RMS distance from the plane over the radius beyond which the samples are refused as no
  // turn about one axis (a tilt theta spreads them by about theta / sqrt 2).
  double max_tilt_spread = 0.2;

  // A finite loss scale >= 0, at least one iteration, an axis ratio limit >= 1 and a tilt
  // spread limit > 0 (either may be infinite: never refused).
  Status validate() const;
};

struct PlanarFit {
  Calibration calibration;                          // A, b, A_std, b_std; reference R (raw units, estimated)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // n, the turn axis in the sensor frame
  double sigma = 0.0;                               // robust spread of the residual, raw units
  double loss_scale = 0.0;
  std::size_t downweighted = 0;
  std::size_t screened = 0;  // beyond 5 robust sigmas across the plane or off the ellipse
  double tilt_spread = 0.0;  // RMS distance from the plane / R
  double axis_ratio = 1.0;   // the ellipse's longer axis over its shorter
  // The turn's coverage: how many of the heading sectors hold samples.
  int covered_sectors = 0;
  std::vector<std::string> missing;  // empty arcs, largest first: "heading 90-180 deg"
  double heading_error_deg = 0.0;    // worst-case one-sigma heading error from the uncertainty
  int jackknife_blocks = 0;          // time blocks of the jackknife behind the errors (0: white only)
  double white_to_honest = 1.0;      // the centre's largest honest over white-noise standard error
};

// Refuses what the samples cannot determine (too short an arc, no ellipse), saying why.
// `block`: each sample's time block for the jackknife (as fit_ml); empty: white errors only.
Expected<PlanarFit> fit_planar(const Samples& x, const PlanarOptions& options, std::span<const int> block = {});

}  // namespace triax
