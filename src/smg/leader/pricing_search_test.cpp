#include "smg/leader/pricing_search.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "random_games.hpp"
#include "smg/demand_game/stage_game.hpp"
#include "smg/io/scenario_file.hpp"
#include "smg/leader/leader_payoff.hpp"
#include "smg/model/error.hpp"

namespace smg {
namespace {

// Two users (θ = 2, 3, D = {0, 1}), two stages, two levels, p¹ = (1, 0).
const char* kTwoByTwo = R"(
[renewables]
forecast = [10, 20]
levels = [1, -1]
transition = [[0.5, 0.5], [0.25, 0.75]]
initial = [1, 0]
[pricing]
alpha = 2
beta = 1
gamma1 = 1
gamma2 = 1
[leader]
unit_cost = 1
penalty = 0.1
target = 5
[[users]]
theta = [2, 3]
dmax = 1
)";

TEST(LeaderPayoff, MatchesAHandComputationOnTwoUsersTwoStages) {
  const Scenario s = parse_scenario(kTwoByTwo, "two-by-two");
  const DemandGameSolution sol = DemandGameSolver(s).solve(s.pricing, {});
  // Both users buy their one unit everywhere (θ ≥ 2 far above every price), D = 2.
  for (const StageOutcome& o : sol.outcomes) EXPECT_EQ(o.total_demand, 2);
  // P = α/(n e + γ1)·D + β/(e + γ2) with n = 2; stage payoff P·D − C(D − e) − ½k(D − e − r0)².
  auto stage = [](double e) {
    const double price = 2.0 / (2 * e + 1) * 2 + 1.0 / (e + 1);
    return price * 2 - (2 - e) - 0.05 * (2 - e - 5) * (2 - e - 5);
  };
  // Stage 1 at e = 11 surely; stage 2 at e = 21 or 19 with probability 1/2 each.
  const double expected = stage(11) + 0.5 * stage(21) + 0.5 * stage(19);
  EXPECT_FALSE(sol.leader_payoff) << "the demand-game solver does not evaluate the leader";
  EXPECT_NEAR(expected_leader_payoff(*s.leader, sol.outcomes), expected, 1e-12);
  EXPECT_NEAR(*leader_payoff(s.leader, sol), expected, 1e-12);
}

TEST(PricingSearch, BestPointIsTheMaximumOfTheGridAndEqualsEnumeration) {
  const Scenario s = parse_scenario(kTwoByTwo, "two-by-two");
  const DemandGameSolver solver(s);
  PricingGrid grid{{0.5, 1, 2, 4, 8}, {0.5, 1, 2, 3}};
  const PricingSearchResult r = search_pricing(s, solver, grid, {});
  ASSERT_EQ(r.grid.size(), 20u);
  double best = -std::numeric_limits<double>::infinity();
  for (const PricingGridPoint& p : r.grid) best = std::max(best, p.leader_payoff);
  EXPECT_EQ(r.best().leader_payoff, best);
  ASSERT_TRUE(r.best_solution);
  EXPECT_EQ(*r.best_solution->ne_gap, 0);
  // Each grid point's U equals U at the equilibrium found by enumerating all profiles
  // (the unique potential maximiser here: no ties at these prices).
  for (const PricingGridPoint& p : r.grid) {
    PricingRule rule = s.pricing;
    rule.alpha = p.alpha;
    rule.beta = p.beta;
    double u = 0;
    const std::vector<double> reach = s.chain.reach_probabilities();
    for (int t = 0; t < 2; ++t)
      for (int l = 0; l < 2; ++l) {
        const double e = s.chain.energy(t, l);
        const StageGame g(s.users, rule.coefficients(e, 2));
        double best_phi = -std::numeric_limits<double>::infinity();
        std::vector<std::int32_t> arg;
        testing::for_each_profile(s.users, [&](const std::vector<std::int32_t>& d) {
          if (g.potential(d) > best_phi) best_phi = g.potential(d), arg = d;
        });
        const double D = static_cast<double>(StageGame::total(arg));
        u += reach[t * 2 + l] * stage_leader_payoff(*s.leader, rule.price(D, e, 2), D, e);
      }
    EXPECT_NEAR(p.leader_payoff, u, 1e-12) << "alpha " << p.alpha << " beta " << p.beta;
  }
}

TEST(PricingSearch, NeedsLeaderCosts) {
  std::string text = kTwoByTwo;
  text.replace(text.find("[leader]"), std::string("[leader]\nunit_cost = 1\npenalty = 0.1\ntarget = 5\n").size(), "");
  const Scenario s = parse_scenario(text, "no-leader");
  const DemandGameSolver solver(s);
  EXPECT_THROW(search_pricing(s, solver, PricingGrid{{1}, {1}}, {}), Error);
}

// The edge test on hand-made results: which point is best decides, not its place in the list.
PricingSearchResult grid_with_best(std::vector<double> alphas, std::vector<double> betas, double alpha, double beta) {
  PricingSearchResult r;
  for (double a : alphas)
    for (double b : betas) {
      if (a == alpha && b == beta) r.best_index = r.grid.size();
      r.grid.push_back({a, b, a == alpha && b == beta ? 1.0 : 0.0, std::nullopt});
    }
  return r;
}

TEST(PricingGridEdge, NamesTheEdgesTheBestPointLiesOn) {
  const PricingGridEdge inside = best_on_grid_edge(grid_with_best({19, 20, 21}, {19, 20, 21}, 20, 20));
  EXPECT_FALSE(inside.any());
  EXPECT_TRUE(inside.names().empty());
  EXPECT_EQ(inside.describe(), "");
  const PricingGridEdge corner = best_on_grid_edge(grid_with_best({19, 20, 21}, {19, 20, 21}, 21, 19));
  EXPECT_TRUE(corner.any());
  EXPECT_EQ(corner.names(), (std::vector<std::string>{"alpha_max", "beta_min"}));
  EXPECT_EQ(corner.describe(), "the largest α (21) and the smallest β (19)");
  // Unsorted axes: the edge is the smallest or largest value, not the first or last listed.
  const PricingGridEdge unsorted = best_on_grid_edge(grid_with_best({20, 21, 19}, {3, 1, 2}, 21, 1));
  EXPECT_EQ(unsorted.names(), (std::vector<std::string>{"alpha_max", "beta_min"}));
  EXPECT_FALSE(best_on_grid_edge(grid_with_best({20, 21, 19}, {3, 1, 2}, 20, 2)).any());
}

TEST(PricingGridEdge, AnAxisWithOneValueIsNoEdge) {
  const PricingGridEdge fixed_alpha = best_on_grid_edge(grid_with_best({20}, {1, 2, 3}, 20, 2));
  EXPECT_FALSE(fixed_alpha.any());
  EXPECT_EQ(best_on_grid_edge(grid_with_best({20}, {1, 2, 3}, 20, 3)).names(), std::vector<std::string>{"beta_max"});
  EXPECT_FALSE(best_on_grid_edge(grid_with_best({20}, {5}, 20, 5)).any());
  // Two values: the best is on one edge or the other.
  EXPECT_EQ(best_on_grid_edge(grid_with_best({1, 2}, {7}, 1, 7)).describe(), "the smallest α (1)");
}

}  // namespace
}  // namespace smg
