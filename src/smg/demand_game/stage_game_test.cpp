#include "smg/demand_game/stage_game.hpp"

#include <gtest/gtest.h>

#include "random_games.hpp"

namespace smg {
namespace {

using testing::random_coefficients;
using testing::random_population;

// Brute force: the best x over D_i, the smaller on exact ties (the documented rule).
std::int32_t brute_force_best_response(const StageGame& g, const Population& p, std::size_t i, double others) {
  std::int32_t best = p.dmin[i];
  for (std::int32_t x = p.dmin[i] + 1; x <= p.dmax[i]; ++x)
    if (g.response_payoff(i, others, x) > g.response_payoff(i, others, best)) best = x;
  return best;
}

TEST(StageGame, ClosedFormBestResponseEqualsBruteForceOnRandomCases) {
  Rng rng(2024);
  int cases = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const Population p = random_population(rng, 8, 9);
    const StageGame g(p, random_coefficients(rng));
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double others = static_cast<double>(rng.uniform_int(0, 40));
      const std::int32_t br = g.best_response(i, others);
      const std::int32_t brute = brute_force_best_response(g, p, i, others);
      EXPECT_EQ(g.response_payoff(i, others, br), g.response_payoff(i, others, brute))
          << "trial " << trial << " user " << i << " closed form " << br << " brute force " << brute;
      EXPECT_GE(br, p.dmin[i]);
      EXPECT_LE(br, p.dmax[i]);
      ++cases;
    }
  }
  EXPECT_EQ(cases, 3200);
}

TEST(StageGame, BestResponseAtExactTiesTakesTheSmallerAction) {
  // f(x) = (θ − b − a·D_−i)·x − a·x² with a = 0.5, b = 0, D_−i = 0, θ = 1.5: x* = 1.5 and
  // f(1) = f(2) = 1 exactly in binary floating point.
  const Population p = testing::make_population({1.5}, {0}, {4});
  const StageGame g(p, {0.5, 0.0});
  ASSERT_EQ(g.response_payoff(0, 0, 1), g.response_payoff(0, 0, 2));
  EXPECT_EQ(g.best_response(0, 0), 1);
  EXPECT_EQ(brute_force_best_response(g, p, 0, 0), 1);
}

TEST(StageGame, BestResponseClipsToTheDemandSet) {
  const Population p = testing::make_population({100.0, 0.01}, {1, 2}, {3, 5});
  const StageGame g(p, {0.1, 1.0});
  EXPECT_EQ(g.best_response(0, 0), 3);   // x* = 499.5, above dmax
  EXPECT_EQ(g.best_response(1, 10), 2);  // x* < 0, below dmin
}

TEST(StageGame, WithoutTheFactorTwoTheSourceFormulaPicksAWrongAction) {
  // θ = 2, a = 0.25, b = 0, D_−i = 0: the true maximiser of 2x − x²/4 is x = 4; the
  // formula without the factor 2, (θ − b − a·D_−i)/a = 8, would pick dmax = 6 instead.
  const Population p = testing::make_population({2.0}, {0}, {6});
  const StageGame g(p, {0.25, 0.0});
  EXPECT_EQ(g.best_response(0, 0), 4);
  EXPECT_GT(g.response_payoff(0, 0, 4), g.response_payoff(0, 0, 6));
}

TEST(StageGame, PayoffDifferencesEqualPotentialDifferences) {
  Rng rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    const Population p = random_population(rng, 1 + static_cast<std::size_t>(rng.uniform_int(0, 6)), 6);
    const StageGame g(p, random_coefficients(rng));
    std::vector<std::int32_t> d(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) d[i] = static_cast<std::int32_t>(rng.uniform_int(p.dmin[i], p.dmax[i]));
    const std::size_t i = static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(p.size()) - 1));
    std::vector<std::int32_t> deviated = d;
    deviated[i] = static_cast<std::int32_t>(rng.uniform_int(p.dmin[i], p.dmax[i]));
    const double payoff_change = g.payoff(i, deviated[i], static_cast<double>(StageGame::total(deviated))) -
                                 g.payoff(i, d[i], static_cast<double>(StageGame::total(d)));
    EXPECT_NEAR(payoff_change, g.potential(deviated) - g.potential(d), 1e-9) << "trial " << trial;
  }
}

TEST(StageGame, NeGapIsTheLargestUnilateralGainByEnumeration) {
  Rng rng(99);
  for (int trial = 0; trial < 200; ++trial) {
    const Population p = random_population(rng, 4, 5);
    const StageGame g(p, random_coefficients(rng));
    std::vector<std::int32_t> d(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) d[i] = static_cast<std::int32_t>(rng.uniform_int(p.dmin[i], p.dmax[i]));
    double gap = 0;
    const double D = static_cast<double>(StageGame::total(d));
    for (std::size_t i = 0; i < p.size(); ++i)
      for (std::int32_t x = p.dmin[i]; x <= p.dmax[i]; ++x)
        gap = std::max(gap, g.payoff(i, x, D - d[i] + x) - g.payoff(i, d[i], D));
    EXPECT_NEAR(g.ne_gap(d), gap, 1e-12) << "trial " << trial;
  }
}

}  // namespace
}  // namespace smg
