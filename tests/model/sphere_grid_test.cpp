#include "triax/model/sphere_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "test_helpers.hpp"
#include "triax/quality/coverage.hpp"

namespace triax::model {
namespace {

TEST(SphereGrid, CellsTileTheSphereNearlyEqually) {
  const auto& grid = SphereGrid::instance();
  double total = 0;
  for (int c = 0; c < SphereGrid::kCells; ++c) {
    const double a = grid.solid_angle(c);
    total += a;
    EXPECT_GT(a, 0.95 * 4 * M_PI / 80);
    EXPECT_LT(a, 1.15 * 4 * M_PI / 80);
    EXPECT_EQ(grid.cell(grid.centre(c)), c);
    // A triangle has three edges, each shared with one other cell.
    EXPECT_EQ(grid.neighbours(c).size(), 3u);
  }
  EXPECT_NEAR(total, 4 * M_PI, 1e-9);
}

// A direction belongs to the cell whose spherical triangle contains it.
TEST(SphereGrid, CellIsTheContainingTriangle) {
  const auto& grid = SphereGrid::instance();
  sim::Random rng(7);
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d d = rng.unit_vector();
    const auto& [a, b, c] = grid.corners(grid.cell(d));
    const double s = a.cross(b).dot(c) > 0 ? 1 : -1;
    EXPECT_GE(s * a.cross(b).dot(d), -1e-12);
    EXPECT_GE(s * b.cross(c).dot(d), -1e-12);
    EXPECT_GE(s * c.cross(a).dot(d), -1e-12);
  }
}

// The cell from the four first-octant centres is the cell of the nearest of all twenty,
// the first of equals: over random directions, and where it is hardest to tell (the cells'
// corners and edges, the axes, coordinates of 0 and next to 0, both signs, any length).
TEST(SphereGrid, CellEqualsTheSearchOfEveryFace) {
  const auto& grid = SphereGrid::instance();
  sim::Random rng(11);
  std::vector<Eigen::Vector3d> hard;
  for (int c = 0; c < SphereGrid::kCells; ++c) {
    const auto& [a, b, e] = grid.corners(c);
    for (const Eigen::Vector3d& p : {a, b, e, Eigen::Vector3d(a + b), Eigen::Vector3d(b + e), Eigen::Vector3d(e + a)}) {
      hard.push_back(p);
      hard.push_back(p + 1e-15 * rng.unit_vector());
    }
  }
  for (int x = -1; x <= 1; ++x) {
    for (int y = -1; y <= 1; ++y) {
      for (int z = -1; z <= 1; ++z) {
        if (x != 0 || y != 0 || z != 0) hard.emplace_back(x, y, z);
      }
    }
  }
  for (double tiny : {1e-300, 1e-20, 1e-13, 1e-12, 1e-11, -1e-13}) {
    for (int i = 0; i < 200; ++i) {
      Eigen::Vector3d d = rng.unit_vector();
      d[i % 3] = tiny;
      hard.push_back(d);
    }
  }
  for (const Eigen::Vector3d& d : hard) {
    for (double scale : {1.0, -1.0, 48.0, 1e-5}) {
      ASSERT_EQ(grid.cell(scale * d), grid.cell_by_search(scale * d)) << (scale * d).transpose();
    }
  }
  for (int i = 0; i < 1000000; ++i) {
    const Eigen::Vector3d d = rng.unit_vector() * std::exp(rng.uniform(-5, 5));
    ASSERT_EQ(grid.cell(d), grid.cell_by_search(d)) << d.transpose();
  }
}

TEST(SphereGrid, DirectionNames) {
  EXPECT_EQ(direction_name(Eigen::Vector3d(0, 0, -3)), "-z");
  EXPECT_EQ(direction_name(Eigen::Vector3d(1, -1, 0.1)), "+x-y");
  EXPECT_EQ(direction_name(Eigen::Vector3d(1, 1, 1)), "+x+y+z");
}

TEST(Coverage, UpperHemisphereMissesTheBottom) {
  sim::Random rng(3);
  Eigen::Matrix3Xd d(3, 5000);
  for (int i = 0; i < d.cols(); ++i) {
    Eigen::Vector3d u = rng.unit_vector();
    if (u.z() < 0) u.z() = -u.z();
    d.col(i) = u;
  }
  const Coverage c = coverage_of_directions(d);
  // 40 cells above the equator plane or crossing it: between 40 and 60 covered.
  EXPECT_GE(c.covered_cells, 40);
  EXPECT_LE(c.covered_cells, 60);
  ASSERT_EQ(c.missing.size(), 1u);
  EXPECT_EQ(c.missing[0].direction, "-z");
  EXPECT_NE(c.describe().find("none around -z"), std::string::npos) << c.describe();
}

// Only the two poles: the gap is the band between them, which has no one direction.
TEST(Coverage, TwoPolesMissTheBandBetween) {
  sim::Random rng(5);
  Eigen::Matrix3Xd d(3, 4000);
  for (int i = 0; i < d.cols(); ++i) {
    Eigen::Vector3d u = rng.unit_vector();
    while (std::abs(u.z()) < 0.9) u = rng.unit_vector();
    d.col(i) = u;
  }
  const Coverage c = coverage_of_directions(d);
  ASSERT_EQ(c.missing.size(), 1u);
  EXPECT_EQ(c.missing[0].direction, "a band around the sphere");
  EXPECT_NE(c.describe().find("none in a band around the sphere ("), std::string::npos) << c.describe();
}

TEST(Coverage, FullSphereIsComplete) {
  sim::Random rng(4);
  Eigen::Matrix3Xd d(3, 5000);
  for (int i = 0; i < d.cols(); ++i) d.col(i) = rng.unit_vector();
  const Coverage c = coverage_of_directions(d);
  EXPECT_EQ(c.covered_cells, 80);
  EXPECT_TRUE(c.missing.empty());
}

}  // namespace
}  // namespace triax::model
