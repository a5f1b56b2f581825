#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/leader/leader_payoff.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include "smg/demand_game/stage_game.hpp"
#include "smg/inputs/scenario_file.hpp"

namespace smg {
namespace {

Scenario many_users(int count) {
  return parse_scenario(R"(
[renewables]
forecast = [100, 300, 200]
levels = [50, 0, -50]
transition = [[0.6, 0.3, 0.1], [0.2, 0.5, 0.3], [0.1, 0.3, 0.6]]
initial = [0, 1, 0]
[pricing]
alpha = 200
beta = 60
gamma1 = 1
gamma2 = 1
[leader]
unit_cost = 1
penalty = 0.001
target = 10
[[users]]
count = )" + std::to_string(count) +
                            R"(
dmax = 4
theta = { distribution = "uniform", low = 0.5, high = 1.5, seed = 3 }
[[users]]
count = 300
dmin = 1
dmax = 6
theta = 1.1
)",
                        "many");
}

TEST(DemandGameSolver, ValuesTotalsAndPricesAgreeWithADirectComputation) {
  const Scenario s = many_users(700);
  const DemandGameSolution sol = DemandGameSolver(s).solve(s.pricing, {});
  const std::size_t n = s.users.size();
  const std::vector<double> reach = s.chain.reach_probabilities();
  std::vector<double> values(n, 0.0);
  for (int k = 0; k < s.chain.stage_games(); ++k) {
    const StageOutcome& o = sol.outcomes[k];
    const double e = s.chain.energy(k / 3, k % 3);
    EXPECT_EQ(o.e, e);
    EXPECT_EQ(o.probability, reach[k]);
    std::vector<std::int32_t> d(n);
    for (std::size_t i = 0; i < n; ++i) d[i] = sol.demand(k, i);
    const double D = static_cast<double>(StageGame::total(d));
    EXPECT_EQ(o.total_demand, D);
    const double price = s.pricing.price(D, k / 3, k % 3, e, n);
    EXPECT_NEAR(o.price, price, 1e-12);
    const StageGame g(s.users, s.pricing.coefficients(k / 3, k % 3, e, n));
    EXPECT_NEAR(*o.potential, g.potential(d), 1e-9 * std::abs(g.potential(d)));
    EXPECT_EQ(*o.ne_gap, g.ne_gap(d));
    for (std::size_t i = 0; i < n; ++i) values[i] += reach[k] * (s.users.theta[i] * d[i] - price * d[i]);
  }
  for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(sol.values[i], values[i], 1e-12) << "user " << i;
  EXPECT_EQ(*sol.ne_gap, 0.0);
}

TEST(DemandGameSolver, TotalsOnlyGivesTheSameTotalsAndLeaderPayoff) {
  const Scenario s = many_users(500);
  const DemandGameSolver solver(s);
  DemandGameOptions totals_only;
  totals_only.profiles = false;
  const DemandGameSolution full = solver.solve(s.pricing, {}), fast = solver.solve(s.pricing, totals_only);
  EXPECT_FALSE(fast.has_profiles());
  EXPECT_FALSE(fast.ne_gap);
  for (std::size_t k = 0; k < full.outcomes.size(); ++k)
    EXPECT_EQ(full.outcomes[k].total_demand, fast.outcomes[k].total_demand);
  EXPECT_EQ(expected_leader_payoff(*s.leader, full.outcomes), expected_leader_payoff(*s.leader, fast.outcomes));
}

TEST(DemandGameSolver, ResultDoesNotDependOnTheNumberOfThreads) {
  const Scenario s = many_users(20000);  // several evaluation blocks
  const DemandGameSolver solver(s);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const DemandGameSolution one = solver.solve(s.pricing, {});
  omp_set_num_threads(3);
  const DemandGameSolution three = solver.solve(s.pricing, {});
  omp_set_num_threads(threads);
  EXPECT_EQ(one.demands, three.demands);
  EXPECT_EQ(one.values, three.values);
  for (std::size_t k = 0; k < one.outcomes.size(); ++k)
    EXPECT_EQ(*one.outcomes[k].potential, *three.outcomes[k].potential);
  EXPECT_EQ(*one.expected_potential, *three.expected_potential);
}

// The solver's pass skips the exact gain of users clear of both best-response bounds;
// every stage game's gap must still be exactly StageGame::ne_gap of its profile, also
// far from equilibrium (FIP stopped after a few iterations) and with two-byte demands.
TEST(DemandGameSolver, NeGapOfEveryStageGameIsExactAlsoAwayFromEquilibrium) {
  Scenario s = many_users(5000);
  s.users.dmax.assign(s.users.size(), 300);
  s.users.cmax = s.users.dmax;
  const DemandGameSolver solver(s);
  DemandGameOptions fip;
  fip.solver = DemandSolverKind::Fip;
  fip.fip.max_iterations = 3;
  for (const DemandGameOptions& o : {DemandGameOptions{}, fip}) {
    const DemandGameSolution sol = solver.solve(s.pricing, o);
    ASSERT_EQ(sol.demands.bytes_per_demand(), 2u);
    double largest = 0;
    for (std::size_t k = 0; k < sol.outcomes.size(); ++k) {
      std::vector<std::int32_t> d(s.users.size());
      for (std::size_t i = 0; i < d.size(); ++i) d[i] = sol.demand(static_cast<int>(k), i);
      const StageGame g(s.users, {sol.outcomes[k].a, sol.outcomes[k].b});
      EXPECT_EQ(*sol.outcomes[k].ne_gap, g.ne_gap(d)) << sol.solver << ", stage game " << k;
      largest = std::max(largest, g.ne_gap(d));
    }
    EXPECT_EQ(*sol.ne_gap, largest);
    if (o.solver == DemandSolverKind::Fip) {
      EXPECT_GT(largest, 1e-3);  // far from equilibrium
    }
  }
}

TEST(DemandGameSolver, FipAndPotentialBothCertifyAndFipNeverBeatsTheMaximiser) {
  const Scenario s = many_users(40);
  const DemandGameSolver solver(s);
  const DemandGameSolution pot = solver.solve(s.pricing, {});
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    DemandGameOptions o;
    o.solver = DemandSolverKind::Fip;
    o.fip.seed = seed;
    const DemandGameSolution fip = solver.solve(s.pricing, o);
    ASSERT_TRUE(fip.fip && fip.fip->converged);
    EXPECT_LE(*fip.ne_gap, o.fip.tolerance);
    for (std::size_t k = 0; k < fip.outcomes.size(); ++k)
      EXPECT_LE(*fip.outcomes[k].potential, *pot.outcomes[k].potential + 1e-9) << "stage game " << k;
  }
}

}  // namespace
}  // namespace smg
