#include "smg/leader/pricing_search.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "random_games.hpp"
#include "smg/demand_game/stage_game.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/bills.hpp"
#include "smg/leader/flat_tariff.hpp"
#include "smg/leader/leader_payoff.hpp"
#include "smg/util/error.hpp"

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
        const StageGame g(s.users, rule.coefficients(t, l, e, 2));
        double best_phi = -std::numeric_limits<double>::infinity();
        std::vector<std::int32_t> arg;
        testing::for_each_profile(s.users, [&](const std::vector<std::int32_t>& d) {
          if (g.potential(d) > best_phi) best_phi = g.potential(d), arg = d;
        });
        const double D = static_cast<double>(StageGame::total(arg));
        u += reach[t * 2 + l] * stage_leader_payoff(*s.leader, rule.price(D, t, l, e, 2), D, e);
      }
    EXPECT_NEAR(p.leader_payoff, u, 1e-12) << "alpha " << p.alpha << " beta " << p.beta;
  }
}

// 1000 users with D up to {0..300} and a price slope at which a·300 is about the θ spread:
// hundreds of users take part of their range at each stage game. Every grid point's totals
// (solved for totals only) equal the heap greedy's, U equals U from those totals, and the
// best point is the brute-force best.
TEST(PricingSearch, WideDemandRangesGiveTheBruteForceTotalsPayoffsAndBestPoint) {
  const Scenario s = parse_scenario(R"(
[renewables]
forecast = [100, 150, 80]
levels = [10, -10]
transition = [[0.6, 0.4], [0.3, 0.7]]
[pricing]
alpha = 100
beta = 30
gamma1 = 1
gamma2 = 1
[pricing.grid]
alpha = [50, 100, 200]
beta = [10, 30, 60]
[leader]
unit_cost = 0.1
penalty = 1e-4
target = 0
[[users]]
count = 700
theta = { distribution = "uniform", low = 0.9, high = 1.5, seed = 3 }
dmax = 300
[[users]]
count = 300
theta = { distribution = "uniform", low = 0.8, high = 1.6, seed = 4 }
dmin = 2
dmax = 60
)",
                                    "wide-d");
  const DemandGameSolver solver(s);
  const PricingSearchResult r = search_pricing(s, solver, *s.grid, {});
  ASSERT_EQ(r.grid.size(), 9u);
  const std::size_t n = s.users.size();
  const std::vector<double> reach = s.chain.reach_probabilities();
  std::size_t best = 0;
  std::vector<double> brute;
  for (const PricingGridPoint& p : r.grid) {
    PricingRule rule = s.pricing;
    rule.alpha = p.alpha;
    rule.beta = p.beta;
    const DemandGameSolution totals = solver.solve(rule, {});
    double u = 0;
    for (int t = 0; t < s.chain.stages(); ++t)
      for (int l = 0; l < s.chain.levels(); ++l) {
        const int k = t * s.chain.levels() + l;
        const double e = s.chain.energy(t, l);
        const std::vector<std::int32_t> d = testing::heap_greedy(s.users, rule.coefficients(t, l, e, n));
        const auto D = static_cast<double>(StageGame::total(d));
        EXPECT_EQ(totals.outcomes[k].total_demand, D) << "alpha " << p.alpha << " beta " << p.beta << " stage " << k;
        u += reach[k] * stage_leader_payoff(*s.leader, rule.price(D, t, l, e, n), D, e);
      }
    EXPECT_NEAR(p.leader_payoff, u, 1e-12 * std::abs(u)) << "alpha " << p.alpha << " beta " << p.beta;
    brute.push_back(u);
    if (u > brute[best]) best = brute.size() - 1;
  }
  EXPECT_EQ(r.best_index, best);
  // The certified best point, solved with profiles, sums to the same totals user by user.
  ASSERT_TRUE(r.best_solution);
  EXPECT_EQ(*r.best_solution->ne_gap, 0);
  for (std::size_t k = 0; k < r.best_solution->outcomes.size(); ++k) {
    std::int64_t sum = 0;
    for (std::size_t i = 0; i < n; ++i) sum += r.best_solution->demands(k, i);
    EXPECT_EQ(static_cast<double>(sum), r.best_solution->outcomes[k].total_demand) << "stage " << k;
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

// With constraints the answer is the best feasible point, found here by enumeration: each point
// solved with profiles and checked on its own (the constraints' arithmetic is tested in
// tariff_constraints_test.cpp), not through the search.
TEST(PricingSearch, WithConstraintsTheBestIsTheBestFeasiblePointAndTheBindingOnesAreNamed) {
  const Scenario s = load_scenario(SMG_SOURCE_DIR "/scenarios/example2_50_users.toml");
  const DemandGameSolver solver(s);
  PricingGrid grid;
  for (int k = 0; k <= 10; ++k) grid.alpha.push_back(15 + k), grid.beta.push_back(15 + k);
  const PricingSearchResult free = search_pricing(s, solver, grid, {});
  const StageOutcome* top = nullptr;  // the unconstrained answer's highest reachable price
  for (const StageOutcome& o : free.best_solution->outcomes)
    if (o.probability > 0 && (!top || o.price > top->price)) top = &o;
  const std::vector<GroupBill> flat = group_bills(s.users, flat_tariff_response(s, 0.9), 7);

  PricingSearchOptions options;
  options.constraints.price_cap = 0.999 * top->price;  // the free answer breaks it
  options.constraints.bill_increase_max = 0.2;
  options.flat_bills = flat;
  const PricingSearchResult r = search_pricing(s, solver, grid, options);

  std::optional<std::size_t> best;
  DemandGameOptions profiles;
  for (std::size_t k = 0; k < r.grid.size(); ++k) {
    PricingRule rule = s.pricing;
    rule.alpha = r.grid[k].alpha;
    rule.beta = r.grid[k].beta;
    const DemandGameSolution sol = solver.solve(rule, profiles);
    const bool ok =
        feasible(check_constraints(options.constraints, sol.outcomes, 7, group_bills(s.users, sol), flat));
    EXPECT_EQ(r.grid[k].feasible, ok) << k;
    const double u = expected_leader_payoff(*s.leader, sol.outcomes);
    EXPECT_NEAR(r.grid[k].leader_payoff, u, 1e-9) << k;
    if (ok && (!best || u > r.grid[*best].leader_payoff)) best = k;
  }
  ASSERT_TRUE(best);
  EXPECT_EQ(r.best_index, *best);
  EXPECT_NE(r.best_index, free.best_index);
  EXPECT_LT(r.best().leader_payoff, free.best().leader_payoff);
  EXPECT_EQ(r.unconstrained_best_index, free.best_index);
  EXPECT_TRUE(feasible(r.best_checks));
  EXPECT_EQ(r.best_checks.size(), 2u);  // the cap, and one bill per group (one group)
  ASSERT_FALSE(r.binding.empty());
  EXPECT_EQ(r.binding[0], "price_cap");
  EXPECT_TRUE(r.best_solution && r.best_solution->ne_gap);

  // A cap below every price: no point is feasible, and the error says by how much the nearest misses.
  options.constraints.price_cap = 1e-6;
  try {
    search_pricing(s, solver, grid, options);
    ADD_FAILURE() << "an infeasible set must be refused";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("constraints"), std::string::npos) << m;
    EXPECT_NE(m.find("no point of the 11 × 11 grid satisfies them"), std::string::npos) << m;
    EXPECT_NE(m.find("price_cap is"), std::string::npos) << m;
  }
}

// Every grid point of G2 carries the NE gap of its solved profile (grid.csv's ne_gap): the largest
// gain of a unilateral deviation, found here by trying every other demand of every user at the
// profile a full solve gives, on the two-by-two game and on 40 seeded random users.
TEST(PricingSearch, EveryGridPointCarriesTheNeGapOfItsProfile) {
  const Scenario two = parse_scenario(kTwoByTwo, "two-by-two");
  Rng rng(7);
  Scenario wide = two;
  wide.users = testing::random_population(rng, 40, 6);
  for (const Scenario* s : {&two, const_cast<const Scenario*>(&wide)}) {
    const DemandGameSolver solver(*s);
    const PricingGrid grid{{0.5, 1, 2, 4, 8}, {0.5, 1, 2, 3}};
    const PricingSearchResult r = search_pricing(*s, solver, grid, {});
    const std::size_t n = s->users.size();
    for (const PricingGridPoint& p : r.grid) {
      SCOPED_TRACE(::testing::Message() << n << " users, alpha " << p.alpha << ", beta " << p.beta);
      PricingRule rule = s->pricing;
      rule.alpha = p.alpha;
      rule.beta = p.beta;
      const DemandGameSolution full = solver.solve(rule, {});
      double gap = 0;
      for (int k = 0; k < s->chain.stage_games(); ++k) {
        const double a = full.outcomes[k].a, b = full.outcomes[k].b;
        double total = 0;
        for (std::size_t i = 0; i < n; ++i) total += full.demand(k, i);
        for (std::size_t i = 0; i < n; ++i) {
          // g_i(x) = θ_i·x − (a·(D_−i + x) + b)·x
          const double others = total - full.demand(k, i), theta = s->users.theta[i];
          auto payoff = [&](double x) { return theta * x - (a * (others + x) + b) * x; };
          for (std::int32_t x = s->users.dmin[i]; x <= s->users.dmax[i]; ++x)
            gap = std::max(gap, payoff(x) - payoff(full.demand(k, i)));
        }
      }
      ASSERT_TRUE(p.ne_gap);
      EXPECT_NEAR(*p.ne_gap, gap, 1e-9);
      EXPECT_EQ(*p.ne_gap, *full.ne_gap);
    }
  }
}

}  // namespace
}  // namespace smg
