#include "triax/compare/compare_methods.hpp"

#include <gtest/gtest.h>

#include "triax/sim/simulator.hpp"

namespace triax {
namespace {

TEST(Compare, PaperTableTwoShape) {
  auto simulation = sim::simulate(sim::worst_case(sim::Scenario::tumble, 1));
  ASSERT_TRUE(simulation);
  const io::Recording rec = sim::to_recording(*simulation);
  auto cmp = compare_methods(rec, Sensor::magnetometer, {});
  ASSERT_TRUE(cmp) << cmp.error().message;
  EXPECT_TRUE(cmp->reference_estimated);
  // none + 4 methods (li, merayo, frosio, ml) x (without, with) mean removal.
  ASSERT_EQ(cmp->outcomes.size(), 9u);
  for (const auto& o : cmp->outcomes) {
    if (o.method == "frosio" && !o.centered) {
      EXPECT_FALSE(o.calibration) << "the paper's 'did not converge'";
    } else if (o.method != "none") {
      ASSERT_TRUE(o.calibration) << o.method << ": " << o.failure.message;
      EXPECT_LT(o.figures.norm_rms, 1.25 * 0.2 / 47.95) << o.method;
    }
  }
}

}  // namespace
}  // namespace triax
