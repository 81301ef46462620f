// The ml fit's rows two and four samples at a time must be row_of_sample's, bit for bit:
// the fit's path (and so every CAL.json) depends on each bit of them.
#include "fit/geometric_rows.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>

#include "core/has_avx2.hpp"
#include "triax/sim/random.hpp"

namespace triax::detail {
namespace {

#if defined(__SSE2__)
TEST(GeometricRows, TwoAndFourSamplesAtOnceAreEachAloneBitForBit) {
  sim::Random rng(2026);
  constexpr Eigen::Index n = 2000;
  for (int trial = 0; trial < 300; ++trial) {
    const MagModel model = trial % 3 == 0 ? MagModel::full : trial % 3 == 1 ? MagModel::diagonal : MagModel::hard;
    const int m = model == MagModel::full ? 6 : model == MagModel::diagonal ? 3 : 1;
    Eigen::Matrix3d U = Eigen::Matrix3d::Zero();
    const double scale = std::pow(10.0, rng.uniform(-3, 3));  // raw counts to gauss
    U(0, 0) = rng.uniform(0.5, 2) / scale, U(1, 1) = rng.uniform(0.5, 2) / scale, U(2, 2) = rng.uniform(0.5, 2) / scale;
    if (model == MagModel::full) {
      U(0, 1) = rng.normal() * 0.1 / scale, U(0, 2) = rng.normal() * 0.1 / scale, U(1, 2) = rng.normal() * 0.1 / scale;
    }
    if (model == MagModel::hard) U(1, 1) = U(2, 2) = U(0, 0);
    const Eigen::Vector3d b = scale * rng.normal3(1.0);
    const double H = rng.uniform(20, 60);
    Eigen::Matrix3Xd h(3, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      // On an ellipsoid and off it, some at the centre itself (|x| = 0) and on the axes.
      h.col(i) = b + scale * rng.uniform(0, 2) * rng.unit_vector();
      if (i % 97 == 0) h.col(i) = b;
      if (i % 89 == 0) h(1, i) = b[1], h(2, i) = b[2];
    }
    Eigen::VectorXd r_one(n), r_two(n), r_four(n);
    Eigen::MatrixXd J_one(n, m + 3), J_two(n, m + 3), J_four(n, m + 3);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector3d hi = h.col(i);
      row_of_sample(hi, H, model, U, b, m, r_one[i], &J_one, i);
    }
    for (Eigen::Index i = 0; i + 1 < n; i += 2)
      rows_of_two_samples(&h(0, i), &h(0, i + 1), H, model, U, b, m, r_two.data(), J_two, i);
    if (has_avx2()) {
      for (Eigen::Index i = 0; i + 3 < n; i += 4)
        rows_of_four_samples(&h(0, i), 3, H, model, U, b, m, r_four.data(), J_four, i);
    } else {
      r_four = r_two, J_four = J_two;
    }
    for (Eigen::Index i = 0; i < n; ++i) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(r_one[i]), std::bit_cast<std::uint64_t>(r_two[i]))
          << "r, sample " << i << ", trial " << trial << ": " << r_one[i] << " " << r_two[i];
      ASSERT_EQ(std::bit_cast<std::uint64_t>(r_one[i]), std::bit_cast<std::uint64_t>(r_four[i]))
          << "r, sample " << i << ", trial " << trial << ": " << r_one[i] << " " << r_four[i] << " (four at once)";
      for (int k = 0; k < m + 3; ++k) {
        ASSERT_EQ(std::bit_cast<std::uint64_t>(J_one(i, k)), std::bit_cast<std::uint64_t>(J_two(i, k)))
            << "J(" << i << ", " << k << "), trial " << trial << ": " << J_one(i, k) << " " << J_two(i, k);
        ASSERT_EQ(std::bit_cast<std::uint64_t>(J_one(i, k)), std::bit_cast<std::uint64_t>(J_four(i, k)))
            << "J(" << i << ", " << k << "), trial " << trial << ": " << J_one(i, k) << " " << J_four(i, k)
            << " (four at once)";
      }
    }
  }
}
#endif

}  // namespace
}  // namespace triax::detail
