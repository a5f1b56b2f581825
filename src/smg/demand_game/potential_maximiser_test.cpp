#include "smg/demand_game/potential_maximiser.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "random_games.hpp"
#include "smg/demand_game/stage_game.hpp"

namespace smg {
namespace {

using testing::for_each_profile;
using testing::random_population;

// Coefficients as a scenario would give them: random α, β, γ and renewable energy e.
StageCoefficients random_scenario_coefficients(Rng& rng, std::size_t n) {
  PricingRule rule{0.5 + 30 * rng.uniform01(), 0.5 + 30 * rng.uniform01(), 0.5 + 2 * rng.uniform01(),
                   0.5 + 2 * rng.uniform01()};
  return rule.coefficients(40 * rng.uniform01(), n);
}

TEST(PotentialMaximiser, EqualsTheMaximumOverEveryProfileOnSmallGames) {
  Rng rng(31337);
  int games = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const auto n = static_cast<std::size_t>(rng.uniform_int(1, 5));
    Population p = random_population(rng, n, 5);
    if (trial % 3 == 0)  // many exact ties in θ
      for (double& theta : p.theta) theta = 1.0 + 0.5 * static_cast<double>(rng.uniform_int(0, 1));
    const StageCoefficients c = trial % 2 ? random_scenario_coefficients(rng, n) : testing::random_coefficients(rng);
    const StageGame g(p, c);
    double best = -std::numeric_limits<double>::infinity();
    for_each_profile(p, [&](const std::vector<std::int32_t>& d) { best = std::max(best, g.potential(d)); });

    const PotentialMaximiser maximiser(p);
    std::vector<std::int32_t> d(n);
    const std::int64_t total = maximiser.profile(c, d);
    EXPECT_NEAR(g.potential(d), best, 1e-9) << "trial " << trial;
    EXPECT_EQ(total, StageGame::total(d));
    EXPECT_EQ(maximiser.total(c), total);
    EXPECT_LE(g.ne_gap(d), 1e-12) << "trial " << trial;
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_GE(d[i], p.dmin[i]);
      EXPECT_LE(d[i], p.dmax[i]);
    }
    ++games;
  }
  EXPECT_EQ(games, 600);
}

// The greedy of SPEC 3.7 written naively: scan all users for the unit with the largest
// change of φ, ties to the lower index, while the change is > 0.
std::vector<std::int32_t> naive_greedy(const Population& p, StageCoefficients c) {
  std::vector<std::int32_t> d(p.dmin.begin(), p.dmin.end());
  double D = static_cast<double>(StageGame::total(d));
  while (true) {
    std::size_t best = p.size();
    double best_change = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (d[i] == p.dmax[i]) continue;
      const double change = (p.theta[i] - c.b) - c.a * (d[i] + D + 1);
      if (change > best_change) best = i, best_change = change;
    }
    if (best == p.size()) return d;
    ++d[best];
    ++D;
  }
}

TEST(PotentialMaximiser, MatchesTheNaiveGreedyOnLargerGames) {
  Rng rng(5);
  for (int trial = 0; trial < 60; ++trial) {
    const auto n = static_cast<std::size_t>(rng.uniform_int(20, 300));
    Population p = random_population(rng, n, 8);
    if (trial % 2 == 0)
      for (double& theta : p.theta) theta = 0.9 + 0.1 * static_cast<double>(rng.uniform_int(0, 6));
    const StageCoefficients c = random_scenario_coefficients(rng, n);
    const StageGame g(p, c);
    const std::vector<std::int32_t> expected = naive_greedy(p, c);
    std::vector<std::int32_t> d(n);
    PotentialMaximiser(p).profile(c, d);
    EXPECT_EQ(StageGame::total(d), StageGame::total(expected)) << "trial " << trial;
    EXPECT_NEAR(g.potential(d), g.potential(expected), 1e-9 * (1 + std::abs(g.potential(expected))));
    EXPECT_LE(g.ne_gap(d), 1e-9);
  }
}

TEST(PotentialMaximiser, IdenticalUsersAtATieAreServedLowerIndexFirst) {
  // Three identical users, θ = 3.5, a = 1, b = 0.5, D = {0..3}: every first unit is worth
  // v = θ − a = 2.5 and is taken while v > b + a·D: at D = 0 and D = 1, not at D = 2
  // (2.5 > 2.5 fails). Two of three equal units go to the two lowest indices.
  const Population p = testing::make_population({3.5, 3.5, 3.5}, {0, 0, 0}, {3, 3, 3});
  std::vector<std::int32_t> d(3);
  EXPECT_EQ(PotentialMaximiser(p).profile({1.0, 0.5}, d), 2);
  EXPECT_EQ(d, (std::vector<std::int32_t>{1, 1, 0}));
  EXPECT_EQ(d, naive_greedy(p, {1.0, 0.5}));
}

TEST(PotentialMaximiser, SingleUserAndFixedDemand) {
  const Population p = testing::make_population({2.0}, {2}, {2});
  std::vector<std::int32_t> d(1);
  EXPECT_EQ(PotentialMaximiser(p).profile({0.3, 0.1}, d), 2);
  EXPECT_EQ(d[0], 2);
}

}  // namespace
}  // namespace smg
