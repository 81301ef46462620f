#include "triax/model/sphere_grid.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace triax::model {
namespace {

std::array<Eigen::Vector3d, 12> icosahedron_vertices() {
  const double phi = (1 + std::sqrt(5.0)) / 2;
  std::array<Eigen::Vector3d, 12> v;
  int k = 0;
  for (double s1 : {-1.0, 1.0}) {
    for (double s2 : {-1.0, 1.0}) {
      v[static_cast<std::size_t>(k++)] = Eigen::Vector3d(0, s1, s2 * phi).normalized();
      v[static_cast<std::size_t>(k++)] = Eigen::Vector3d(s1, s2 * phi, 0).normalized();
      v[static_cast<std::size_t>(k++)] = Eigen::Vector3d(s2 * phi, 0, s1).normalized();
    }
  }
  return v;
}

bool same_point(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).squaredNorm() < 1e-18; }

}  // namespace

SphereGrid::SphereGrid() {
  const auto v = icosahedron_vertices();
  // Neighbouring vertices are the nearest: squared chord 1.106 (the next is 2.894).
  constexpr double edge2 = 1.2;
  std::size_t f = 0;
  for (std::size_t i = 0; i < 12; ++i) {
    for (std::size_t j = i + 1; j < 12; ++j) {
      for (std::size_t k = j + 1; k < 12; ++k) {
        if ((v[i] - v[j]).squaredNorm() > edge2 || (v[j] - v[k]).squaredNorm() > edge2 ||
            (v[i] - v[k]).squaredNorm() > edge2) {
          continue;
        }
        Face& face = faces_[f++];
        face.v = {v[i], v[j], v[k]};
        if ((v[j] - v[i]).cross(v[k] - v[i]).dot(v[i]) < 0) std::swap(face.v[1], face.v[2]);
      }
    }
  }
  for (std::size_t fi = 0; fi < faces_.size(); ++fi) {
    Face& face = faces_[fi];
    face.centre = (face.v[0] + face.v[1] + face.v[2]).normalized();
    for (std::size_t e = 0; e < 3; ++e) face.m[e] = (face.v[e] + face.v[(e + 1) % 3]).normalized();
    // Corner k is cut off by the great circle through the two midpoints beside it;
    // the normal points to the corner's side.
    for (std::size_t c = 0; c < 3; ++c) {
      Eigen::Vector3d n = face.m[c].cross(face.m[(c + 2) % 3]);
      if (n.dot(face.v[c]) < 0) n = -n;
      face.cut[c] = n;
    }
    const std::array<std::array<Eigen::Vector3d, 3>, 4> cells = {{{face.v[0], face.m[0], face.m[2]},
                                                                  {face.m[0], face.v[1], face.m[1]},
                                                                  {face.m[2], face.m[1], face.v[2]},
                                                                  {face.m[0], face.m[1], face.m[2]}}};
    for (std::size_t s = 0; s < 4; ++s) {
      const std::size_t c = 4 * fi + s;
      corners_[c] = cells[s];
      centres_[c] = (cells[s][0] + cells[s][1] + cells[s][2]).normalized();
    }
  }
  // The four centres in the first octant, and every centre made exactly their reflection
  // (the sums above round in their own vertex order), so that a reflected centre's dot
  // with d is the same products as the first-octant one's with |d|.
  std::size_t found = 0;
  for (const Face& face : faces_) {
    if (face.centre.minCoeff() > -1e-9 && found < octant_centres_.size()) {
      octant_centres_[found++] = face.centre.cwiseMax(0.0);
    }
  }
  for (std::size_t fi = 0; fi < faces_.size(); ++fi) {
    Eigen::Vector3d& c = faces_[fi].centre;
    for (std::size_t j = 0; j < found; ++j) {
      if (!same_point(c.cwiseAbs(), octant_centres_[j])) continue;
      int octant = 0;
      for (int k = 0; k < 3; ++k) {
        c[k] = c[k] < -1e-9 ? -octant_centres_[j][k] : octant_centres_[j][k];
        if (c[k] < 0) octant |= 1 << k;
      }
      // The octants that reflect the first-octant centre onto this one: those agreeing in
      // every coordinate the centre has (a coordinate of 0 takes either sign).
      for (int o = 0; o < 8; ++o) {
        bool agrees = true;
        for (int k = 0; k < 3; ++k) {
          if (octant_centres_[j][k] != 0 && ((o >> k) & 1) != ((octant >> k) & 1)) agrees = false;
        }
        if (agrees) reflected_face_[j][static_cast<std::size_t>(o)] = static_cast<std::uint8_t>(fi);
      }
    }
  }
  for (int a = 0; a < kCells; ++a) {
    for (int b = 0; b < kCells; ++b) {
      if (a == b) continue;
      int shared = 0;
      for (const auto& p : corners(a)) {
        for (const auto& q : corners(b)) shared += same_point(p, q) ? 1 : 0;
      }
      if (shared == 2) neighbours_[static_cast<std::size_t>(a)].push_back(b);
    }
  }
}

int SphereGrid::cell_by_search(const Eigen::Vector3d& d) const {
  std::size_t best = 0;
  double best_dot = -2;
  for (std::size_t f = 0; f < faces_.size(); ++f) {
    const double dot = faces_[f].centre.dot(d);
    if (dot > best_dot) {
      best_dot = dot;
      best = f;
    }
  }
  return cell_in_face(best, d);
}

int SphereGrid::cell(const Eigen::Vector3d& d) const {
  const Eigen::Vector3d a = d.cwiseAbs();
  // A coordinate this small leaves the other octant's face as near to within rounding.
  if (!(a.minCoeff() > 1e-12 * a.sum())) return cell_by_search(d);
  double dots[4];
  for (std::size_t j = 0; j < 4; ++j) dots[j] = octant_centres_[j].dot(a);
  std::size_t best = 0;
  for (std::size_t j = 1; j < 4; ++j) best = dots[j] > dots[best] ? j : best;
  for (std::size_t j = 0; j < 4; ++j) {
    if (j != best && dots[j] == dots[best]) return cell_by_search(d);  // which comes first decides
  }
  const auto octant = static_cast<std::size_t>((d.x() < 0 ? 1 : 0) | (d.y() < 0 ? 2 : 0) | (d.z() < 0 ? 4 : 0));
  return cell_in_face(reflected_face_[best][octant], d);
}

int SphereGrid::cell_in_face(std::size_t f, const Eigen::Vector3d& d) const {
  const Face& face = faces_[f];
  for (std::size_t c = 0; c < 3; ++c) {
    if (face.cut[c].dot(d) > 0) return static_cast<int>(4 * f + c);
  }
  return static_cast<int>(4 * f + 3);
}

double SphereGrid::solid_angle(int cell) const {
  // Van Oosterom & Strackee: tan(E / 2) = |a . (b x c)| / (1 + a.b + b.c + c.a).
  const auto& [a, b, c] = corners(cell);
  return 2 * std::atan2(std::abs(a.dot(b.cross(c))), 1 + a.dot(b) + b.dot(c) + c.dot(a));
}

const SphereGrid& SphereGrid::instance() {
  static const SphereGrid grid;
  return grid;
}

std::string direction_name(const Eigen::Vector3d& d) {
  std::string best_name;
  double best = -2;
  for (int x = -1; x <= 1; ++x) {
    for (int y = -1; y <= 1; ++y) {
      for (int z = -1; z <= 1; ++z) {
        if (x == 0 && y == 0 && z == 0) continue;
        const double dot = Eigen::Vector3d(x, y, z).normalized().dot(d.normalized());
        if (dot <= best) continue;
        best = dot;
        best_name.clear();
        const int c[3] = {x, y, z};
        for (int k = 0; k < 3; ++k) {
          if (c[k] != 0) best_name += std::string(c[k] > 0 ? "+" : "-") + "xyz"[k];
        }
      }
    }
  }
  return best_name;
}

}  // namespace triax::model
