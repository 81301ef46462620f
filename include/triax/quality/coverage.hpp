// How much of the sphere of directions a recording covers: the calibrated samples'
// directions counted in the 80 cells of model::SphereGrid. The empty cells are grouped
// into connected regions and named by their mean direction, so a user learns what to
// add ("no samples around -z: turn the device upside down").
#pragma once

#include <array>
#include <string>
#include <vector>

#include "triax/core/calibration.hpp"
#include "triax/core/samples.hpp"
#include "triax/model/sphere_grid.hpp"

namespace triax {

struct MissingRegion {
  int cells = 0;
  std::string direction;  // model::direction_name of the region's mean direction, or "a band around the sphere"
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // that mean direction, unit (zero for a band)
  bool band() const { return centre.isZero(); }
};

struct Coverage {
  std::array<std::size_t, model::SphereGrid::kCells> counts{};
  int covered_cells = 0;
  double share = 0.0;                  // covered cells / 80
  std::vector<MissingRegion> missing;  // largest first

  std::string describe() const;  // "45 % of the sphere (36/80 cells); none around -z (20 cells), ..."
};

// What to do to fill `region`, in the sensor's frame: the samples lack the field along its
// direction, so that axis must point along the field ("turn so that -z points along the
// field: down and north in the northern hemisphere").
std::string turn_advice(const MissingRegion& region);

// Cells with at least one sample count as covered.
Coverage coverage_of_directions(const Samples& directions);
Coverage coverage_from_counts(const std::array<std::size_t, model::SphereGrid::kCells>& counts);
// The directions of cal.apply(x).
Coverage coverage(const Samples& x, const Calibration& cal);

}  // namespace triax
