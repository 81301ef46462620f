#include "triax/noise/noise_fit.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "triax/noise/allan.hpp"
#include "triax/noise/noise_sim.hpp"

namespace triax {
namespace {

// How often each term was reported over many recordings, and how often its interval
// held the truth.
struct Coverage {
  int cases = 0;
  int reported[5] = {};
  int inside[5] = {};

  // Simulates `o` for each seed, fits every axis and counts.
  void run(NoiseSimOptions o, int seeds) {
    for (int seed = 1; seed <= seeds; ++seed) {
      o.seed = static_cast<std::uint64_t>(seed);
      auto y = simulate_noise(o);
      ASSERT_TRUE(y);
      const auto factors = averaging_factors(o.samples, 10);
      std::vector<double> tau;
      for (std::size_t m : factors) tau.push_back(static_cast<double>(m) / o.rate_hz);
      for (int axis = 0; axis < 3; ++axis) {
        ++cases;
        Eigen::VectorXd row = y->row(axis).transpose();
        OverlappingAllan allan(factors);
        allan.add(row.data(), static_cast<std::size_t>(row.size()));
        const NoiseFit fit = fit_noise(tau, allan.result().deviation, factors, o.samples);
        for (const NoiseParameter& p : fit.parameters) {
          if (!p.present) continue;
          const auto t = static_cast<int>(p.term);
          ++reported[t];
          const double truth = o.coefficients[p.term];
          EXPECT_GT(truth, 0) << to_string(p.term) << " reported but not simulated";
          if (truth >= p.lower && truth <= p.upper) ++inside[t];
        }
      }
    }
  }

  void print(NoiseTerm t) const {
    const auto k = static_cast<int>(t);
    std::printf("%s: %d of %d reported, %d inside\n", std::string(to_string(t)).c_str(), reported[k], cases, inside[k]);
  }
};

TEST(NoiseFit, ChiSquareQuantilesAgreeWithTables) {
  // Standard table values.
  EXPECT_NEAR(chi_square_quantile(0.975, 1), 5.0239, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.025, 1), 0.000982, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.975, 10), 20.483, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.025, 10), 3.247, 1e-3);
  EXPECT_NEAR(chi_square_quantile(0.5, 100), 99.334, 1e-2);
}

// scipy.stats.chi2.ppf to 17 digits, from 1 to 10^7 degrees of freedom (the edf of short
// averaging times) and from the 5e-5 screen to its mirror. The CDF's log prefix, a ln x - x
// - lgamma(a), loses about 1e-8 to cancellation at a = 5e6; over the density there that is
// a few parts in 10^12 of the quantile, hence 1e-10.
TEST(NoiseFit, ChiSquareQuantilesAgreeWithScipy) {
  const double p[6] = {5e-5, 0.025, 0.5, 0.975, 0.999, 1 - 5e-5};
  const std::vector<std::pair<double, std::array<double, 6>>> table = {
      {1,
       {3.9269908221276709e-09, 0.00098206911717525552, 0.454936423119572, 5.0238861873148881, 10.827566170662733,
        16.44811021000821}},
      {3,
       {0.0032838703689315649, 0.21579528262389785, 2.3659738843753377, 9.3484036044961485, 16.266236196238129,
        22.55474907051515}},
      {10,
       {0.76604672069413171, 3.2469727802368413, 9.3418177655919692, 20.483177350807388, 29.588298445074422,
        37.310673612368781}},
      {1000,
       {835.34932201335835, 914.25715379925896, 999.33341240338098, 1089.5309127749135, 1143.9170926196791,
        1183.4919390227101}},
      {1e5,
       {98269.490980375354, 99125.373300647349, 99999.333334123468, 100878.41530566558, 101387.69553252945,
        101749.35788315462}},
      {1e7,
       {9982610.1678217947, 9991236.6690538954, 9999999.3333333414, 10008767.119557811, 10013825.638891771,
        10017408.68111774}},
  };
  for (const auto& [k, expected] : table) {
    for (std::size_t i = 0; i < 6; ++i) {
      EXPECT_NEAR(chi_square_quantile(p[i], k), expected[i], 1e-10 * expected[i]) << "k " << k << " p " << p[i];
    }
  }
}

TEST(NoiseFit, SimulatedFlickerHasThePlateauOfItsCoefficient) {
  NoiseSimOptions o;
  o.samples = 1 << 18;
  o.coefficients[NoiseTerm::bias_instability] = 2.0;
  auto y = simulate_noise(o);
  ASSERT_TRUE(y);
  const std::vector<std::size_t> factors = {20, 50, 100, 200, 500};
  for (int axis = 0; axis < 3; ++axis) {
    OverlappingAllan allan(factors);
    Eigen::VectorXd row = y->row(axis).transpose();
    allan.add(row.data(), static_cast<std::size_t>(row.size()));
    const auto r = allan.result();
    for (std::size_t k = 0; k < factors.size(); ++k) {
      // Flicker's EDF at these factors is a few thousand: a 10 % band is several sigma.
      EXPECT_NEAR(r.deviation[k] / (0.664 * 2.0), 1.0, 0.1) << "m " << factors[k];
    }
  }
}

// The acceptance: over 20 seeds, the true coefficients lie inside the reported
// 95 % intervals in at least 90 % of the cases where a term is reported (present: its
// interval excludes zero). How often each term is reported is printed; the floor of 10 %
// only keeps the coverage from being vacuous (43 minutes at 100 Hz resolve the rate
// random walk in few recordings).
TEST(NoiseFit, RecoveredCoefficientsLieInTheirOwnIntervals) {
  NoiseSimOptions o;
  o.rate_hz = 100;
  o.samples = 1 << 18;
  o.coefficients[NoiseTerm::quantization] = 2e-5;
  o.coefficients[NoiseTerm::random_walk] = 1e-3;
  o.coefficients[NoiseTerm::bias_instability] = 4.8e-4;
  o.coefficients[NoiseTerm::rate_random_walk] = 1e-4;
  Coverage c;
  c.run(o, 20);
  for (NoiseTerm t : {NoiseTerm::random_walk, NoiseTerm::bias_instability, NoiseTerm::rate_random_walk}) {
    const auto k = static_cast<int>(t);
    c.print(t);
    EXPECT_GE(c.reported[k], c.cases / 10) << to_string(t) << " should be found in some recordings";
    EXPECT_GE(c.inside[k], 0.9 * c.reported[k]) << to_string(t) << ": " << c.inside[k] << " of " << c.reported[k];
  }
  EXPECT_EQ(c.reported[static_cast<int>(NoiseTerm::random_walk)], c.cases);
}

// Quantisation (slope -1) and a rate ramp (slope +1) are found where the data show them.
TEST(NoiseFit, QuantizationAndRampWhereTheyDominate) {
  NoiseSimOptions o;
  o.rate_hz = 100;
  o.samples = 1 << 17;
  o.coefficients[NoiseTerm::quantization] = 1e-3;
  o.coefficients[NoiseTerm::random_walk] = 1e-3;
  o.coefficients[NoiseTerm::rate_ramp] = 1e-5;
  Coverage c;
  c.run(o, 5);
  const int q = static_cast<int>(NoiseTerm::quantization), r = static_cast<int>(NoiseTerm::rate_ramp);
  c.print(NoiseTerm::quantization);
  c.print(NoiseTerm::rate_ramp);
  EXPECT_EQ(c.reported[q], c.cases);
  EXPECT_GE(c.inside[q], 0.9 * c.reported[q]);
  EXPECT_GE(c.reported[r], c.cases / 2);
  EXPECT_GE(c.inside[r], 0.9 * c.reported[r]);
  EXPECT_EQ(c.reported[static_cast<int>(NoiseTerm::bias_instability)], 0);
}

// A MEMS-like gyroscope at 100 Hz: white noise 1e-3 and a flicker floor 1e-4 (and a rate
// random walk when asked).
NoiseSimOptions mems(std::uint64_t seed, std::size_t samples, double rate_random_walk = 0) {
  NoiseSimOptions o;
  o.seed = seed;
  o.samples = samples;
  o.coefficients[NoiseTerm::random_walk] = 1e-3;
  o.coefficients[NoiseTerm::bias_instability] = 1e-4;
  o.coefficients[NoiseTerm::rate_random_walk] = rate_random_walk;
  return o;
}

NoiseFit fit_axis(const Eigen::Matrix3Xd& y, int axis, double rate, const std::vector<std::size_t>& factors) {
  std::vector<double> tau;
  for (std::size_t m : factors) tau.push_back(static_cast<double>(m) / rate);
  Eigen::VectorXd row = y.row(axis).transpose();
  OverlappingAllan allan(factors);
  allan.add(row.data(), static_cast<std::size_t>(row.size()));
  return fit_noise(tau, allan.result().deviation, factors, static_cast<std::size_t>(y.cols()));
}

// A sensor's own filter (the ADIS16405 reads 22-42 % low at 0.01 s): a first-order low-pass
// of 5 Hz and 15 Hz and a moving average over 4 samples, at 100 Hz. The bend is found, left
// out, and N read beyond it within 5 % of the truth on every axis of 6 seeds, its 95 %
// interval holding the truth in at least 90 % of the cases. Read at the shortest tau, as
// before, N was 20-60 % low.
TEST(NoiseFit, WhiteNoiseHoldsBeyondTheSensorsFilter) {
  const struct {
    SensorFilter filter;
    double value;
  } filters[] = {{SensorFilter::low_pass, 5.0}, {SensorFilter::low_pass, 15.0}, {SensorFilter::moving_average, 4.0}};
  for (const auto& f : filters) {
    int cases = 0, inside = 0;
    double worst = 0, shortest_tau_low = 1;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      NoiseSimOptions o = mems(seed, 1 << 19);
      o.filter = f.filter;
      o.filter_value = f.value;
      auto y = simulate_noise(o);
      ASSERT_TRUE(y) << y.error().message;
      const auto factors = averaging_factors(o.samples, 10);
      for (int axis = 0; axis < 3; ++axis) {
        const NoiseFit fit = fit_axis(*y, axis, o.rate_hz, factors);
        EXPECT_GT(fit.filtered_points, 0u) << "filter " << f.value << " seed " << seed;
        const NoiseParameter& n = fit.parameters[static_cast<std::size_t>(NoiseTerm::random_walk)];
        ASSERT_TRUE(n.present);
        ++cases;
        inside += n.lower <= 1e-3 && 1e-3 <= n.upper ? 1 : 0;
        worst = std::max(worst, std::abs(n.value / 1e-3 - 1));
        EXPECT_GE(n.tau_read, fit.fit_from_s);
        ASSERT_TRUE(fit.conventional.white_noise);
        EXPECT_NEAR(*fit.conventional.white_noise / 1e-3, 1.0, 0.1) << "the -1/2 line through the unfiltered region";
        Eigen::VectorXd row = y->row(axis).transpose();
        OverlappingAllan first({1});
        first.add(row.data(), static_cast<std::size_t>(row.size()));
        shortest_tau_low = std::min(shortest_tau_low, first.result().deviation[0] * std::sqrt(0.01) / 1e-3);
      }
    }
    EXPECT_LT(worst, 0.05) << "filter " << f.value;
    EXPECT_GE(inside, 0.9 * cases) << "filter " << f.value << ": " << inside << " of " << cases;
    EXPECT_LT(shortest_tau_low, 0.8) << "the filter should bend the curve at 0.01 s";
  }
}

// The model against the curve. Simulated from the model itself, it is explained (a false
// alarm now and then: at most 1 axis in 10); with a slow oscillation the model lacks (a
// thermostat's 300 s cycle of 5x the flicker floor) the misfit is named where it is.
TEST(NoiseFit, GoodnessOfFitNamesWhatTheModelMisses) {
  int alarms = 0, cases = 0;
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const NoiseSimOptions o = mems(seed, 1 << 18, 1e-5);
    auto y = simulate_noise(o);
    ASSERT_TRUE(y);
    const auto factors = averaging_factors(o.samples, 10);
    for (int axis = 0; axis < 3; ++axis) {
      ++cases;
      alarms += fit_axis(*y, axis, o.rate_hz, factors).goodness.unexplained.empty() ? 0 : 1;
    }
    if (seed <= 3) {
      for (Eigen::Index i = 0; i < y->cols(); ++i)
        (*y)(0, i) += 5e-4 * std::sin(2 * M_PI * static_cast<double>(i) / 100.0 / 300.0);
      const NoiseFit bumped = fit_axis(*y, 0, o.rate_hz, factors);
      ASSERT_FALSE(bumped.goodness.unexplained.empty()) << "seed " << seed;
      bool near_half_period = false;
      for (const auto& r : bumped.goodness.unexplained)
        near_half_period = near_half_period || (r.tau_from <= 300 && r.tau_to >= 60);
      EXPECT_TRUE(near_half_period) << "seed " << seed;
    }
  }
  EXPECT_LE(alarms, cases / 10) << alarms << " false alarms in " << cases;
}

// allantools' spacings.
TEST(NoiseFit, AllantoolsTauSpacings) {
  EXPECT_EQ(averaging_factors(100, TauSpacing::octave, 10), (std::vector<std::size_t>{1, 2, 4, 8, 16, 32}));
  EXPECT_EQ(averaging_factors(1000, TauSpacing::decade, 10),
            (std::vector<std::size_t>{1, 2, 4, 10, 20, 40, 100, 200, 400}));
  EXPECT_EQ(averaging_factors(11, TauSpacing::all, 10), (std::vector<std::size_t>{1, 2, 3, 4, 5}));
  EXPECT_EQ(averaging_factors(1000, TauSpacing::per_decade, 2), averaging_factors(1000, 2));
}

TEST(NoiseSim, OptionsOutOfRangeAreRefusedByValidate) {
  EXPECT_TRUE(NoiseSimOptions{}.validate());
  NoiseSimOptions o;
  o.samples = 1;
  EXPECT_EQ(o.validate().error().message, "samples: expected 2..5e8");
  EXPECT_EQ(simulate_noise(o).error().message, "samples: expected 2..5e8");
  o = {};
  o.filter = SensorFilter::low_pass;
  o.filter_value = 60;
  EXPECT_EQ(o.validate().error().message, "low-pass filter of 60 Hz: expected 0 < f < rate / 2 = 50 Hz");
}

}  // namespace
}  // namespace triax
