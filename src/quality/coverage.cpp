#include "triax/quality/coverage.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace triax {
namespace {
constexpr const char* kBand = "a band around the sphere";
}  // namespace

Coverage coverage_from_counts(const std::array<std::size_t, model::SphereGrid::kCells>& counts) {
  const auto& grid = model::SphereGrid::instance();
  Coverage c;
  c.counts = counts;
  for (std::size_t n : counts) c.covered_cells += n > 0 ? 1 : 0;
  c.share = c.covered_cells / static_cast<double>(model::SphereGrid::kCells);
  // Connected groups of empty cells (sharing an edge), by flood fill.
  std::array<bool, model::SphereGrid::kCells> seen{};
  for (int start = 0; start < model::SphereGrid::kCells; ++start) {
    if (counts[static_cast<std::size_t>(start)] > 0 || seen[static_cast<std::size_t>(start)]) continue;
    std::vector<int> stack = {start};
    seen[static_cast<std::size_t>(start)] = true;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int cells = 0;
    while (!stack.empty()) {
      const int cell = stack.back();
      stack.pop_back();
      sum += grid.centre(cell);
      ++cells;
      for (int n : grid.neighbours(cell)) {
        const auto k = static_cast<std::size_t>(n);
        if (counts[k] > 0 || seen[k]) continue;
        seen[k] = true;
        stack.push_back(n);
      }
    }
    // A region wrapping the sphere (a band) has no meaningful mean direction.
    if (sum.norm() > 0.2 * cells) {
      c.missing.push_back({cells, model::direction_name(sum), sum.normalized()});
    } else {
      c.missing.push_back({cells, kBand, Eigen::Vector3d::Zero()});
    }
  }
  std::stable_sort(c.missing.begin(), c.missing.end(),
                   [](const MissingRegion& a, const MissingRegion& b) { return a.cells > b.cells; });
  return c;
}

std::string turn_advice(const MissingRegion& region) {
  if (region.band()) return "turn the device onto its side and all the way round: a band around the sphere is empty";
  return fmt::format("turn so that {} points along the field (down and north in the northern hemisphere)",
                     region.direction);
}

Coverage coverage_of_directions(const Samples& directions) {
  const auto& grid = model::SphereGrid::instance();
  std::array<std::size_t, model::SphereGrid::kCells> counts{};
  for (Eigen::Index i = 0; i < directions.cols(); ++i) {
    const Eigen::Vector3d d = directions.col(i);
    if (d.squaredNorm() > 0 && d.allFinite()) ++counts[static_cast<std::size_t>(grid.cell(d))];
  }
  return coverage_from_counts(counts);
}

Coverage coverage(const Samples& x, const Calibration& cal) {
  const Eigen::Matrix3Xd d = cal.A * (x.colwise() - cal.b);
  return coverage_of_directions(d);
}

std::string Coverage::describe() const {
  std::string text = fmt::format("{:.0f} % of the sphere ({}/{} cells)", 100 * share, covered_cells,
                                 static_cast<int>(model::SphereGrid::kCells));
  for (std::size_t i = 0; i < missing.size() && i < 4; ++i) {
    const bool band = missing[i].direction == kBand;
    text += fmt::format("{} none {}{} ({} cell{})", i == 0 ? ";" : ",", band ? "in " : "around ", missing[i].direction,
                        missing[i].cells, missing[i].cells == 1 ? "" : "s");
  }
  if (missing.size() > 4) text += fmt::format(" and {} smaller gaps", missing.size() - 4);
  return text;
}

}  // namespace triax
