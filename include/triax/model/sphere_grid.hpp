// A geodesic grid of 80 nearly equal cells over the sphere of directions: the 20 faces of
// an icosahedron, each cut into four by its edge midpoints (ArduPilot's compass
// calibrator uses the same grid). Projected, the centre cell of a face is 1.20x the
// area of its corner cells: every cell is 4 pi / 80 within -5 %..+15 %.
// A direction's cell is exact: the face is the one whose centre is nearest (true of the
// faces of a regular polyhedron), then three great circles through the midpoints split it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace triax::model {

class SphereGrid {
 public:
  static constexpr int kCells = 80;

  SphereGrid();
  // The cell of direction `d` (any length > 0).
  int cell(const Eigen::Vector3d& d) const;
  // The same by its definition: the face of the nearest of the 20 centres (the first of
  // equals), then its cuts. cell() finds that face among four (below), and asks this where
  // the four cannot tell: an exact tie, a coordinate too small to give the octant.
  int cell_by_search(const Eigen::Vector3d& d) const;
  // Unit vector at the cell's centroid, the cell's corners and its solid angle (sr).
  const Eigen::Vector3d& centre(int cell) const { return centres_[static_cast<std::size_t>(cell)]; }
  const std::array<Eigen::Vector3d, 3>& corners(int cell) const { return corners_[static_cast<std::size_t>(cell)]; }
  double solid_angle(int cell) const;
  // The 3 cells sharing an edge with `cell` (a corner is not enough: a thin ring of
  // directions through a vertex must still part the regions on its two sides).
  const std::vector<int>& neighbours(int cell) const { return neighbours_[static_cast<std::size_t>(cell)]; }

  static const SphereGrid& instance();

 private:
  struct Face {
    std::array<Eigen::Vector3d, 3> v;    // corners, counter-clockwise seen from outside
    std::array<Eigen::Vector3d, 3> m;    // midpoints m01, m12, m20 (unit)
    std::array<Eigen::Vector3d, 3> cut;  // normals of the great circles cutting off corner k
    Eigen::Vector3d centre;
  };
  int cell_in_face(std::size_t face, const Eigen::Vector3d& d) const;

  std::array<Face, 20> faces_;
  // The icosahedron is symmetric under each coordinate's reflection: every face centre is
  // one of the four with no negative coordinate, its signs those of the directions nearest
  // it. The nearest face of d is then the nearest of the four to |d| (d's components'
  // magnitudes), reflected into d's octant (bit k: d_k < 0).
  std::array<Eigen::Vector3d, 4> octant_centres_;
  std::array<std::array<std::uint8_t, 8>, 4> reflected_face_{};
  std::array<Eigen::Vector3d, kCells> centres_;
  std::array<std::array<Eigen::Vector3d, 3>, kCells> corners_;
  std::array<std::vector<int>, kCells> neighbours_;
};

// A short name of the direction nearest `d` among the 26 of a cube's faces, edges and
// corners, in the sensor frame: "+z", "-x+y", "+x-y-z".
std::string direction_name(const Eigen::Vector3d& d);

}  // namespace triax::model
