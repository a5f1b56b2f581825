// The sales totals of a profile evaluation (SalesTotals: revenue, renewable surplus, energy from
// controllable generation, the spread of D about its path mean) in all three methods: equal to a
// brute-force enumeration of every joint outcome on tiny games, the exact expectations of the
// surplus and controllable energy within the spread, and lattice = tree = Monte Carlo (within its
// standard errors) on a small game.
#include "smg/storage_game/evaluation.hpp"

#include <gtest/gtest.h>

#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/storage_game/path_tree_evaluation.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

using testing::TinyGameSpec;

/// A random policy whose demand distribution at (t, l) is the same at every storage level (the
/// lattice is exact), each demand's probability split at random over its actions at each b.
Policy stage_only_policy(const StorageGame& game, std::uint64_t seed) {
  Rng rng(seed);
  Policy p;
  p.probability.assign(game.probabilities(), 0.0);
  for (std::size_t i = 0; i < game.classes(); ++i)
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l) {
        std::vector<double> q(static_cast<std::size_t>(game.dmax(i) - game.dmin(i) + 1));
        double sum = 0;
        for (double& x : q) sum += (x = rng.uniform01() < 0.3 ? 0.0 : rng.uniform01());
        if (sum == 0) q[0] = sum = 1;
        for (double& x : q) x /= sum;
        for (int b = 0; b < game.storage_levels(i); ++b) {
          double* pi = p.probability.data() + game.probability_index(i, t, l, b);
          const std::int32_t* demand = game.demands(i, t, l, b);
          const int count = game.action_count(i, t, l, b);
          std::vector<double> weight(static_cast<std::size_t>(count)), total(q.size(), 0.0);
          for (int k = 0; k < count; ++k)
            total[static_cast<std::size_t>(demand[k] - game.dmin(i))] += (weight[k] = 0.1 + rng.uniform01());
          for (int k = 0; k < count; ++k) {
            const auto d = static_cast<std::size_t>(demand[k] - game.dmin(i));
            pi[k] = q[d] * weight[k] / total[d];
          }
        }
      }
  return p;
}

void expect_sales_of_brute_force(const ProfileEvaluation& e, const testing::BruteForceValues& brute,
                                 const std::string& what) {
  EXPECT_NEAR(e.sales.revenue, brute.revenue, 1e-9) << what;
  EXPECT_NEAR(e.sales.surplus, brute.surplus, 1e-9) << what;
  EXPECT_NEAR(e.sales.controllable, brute.controllable, 1e-9) << what;
  // The exact expectations with D as drawn: within the spread above the path-mean ones.
  EXPECT_GE(brute.exact_surplus, e.sales.surplus - 1e-9) << what;
  EXPECT_LE(brute.exact_surplus, e.sales.surplus + e.sales.spread + 1e-9) << what;
  EXPECT_GE(brute.exact_controllable, e.sales.controllable - 1e-9) << what;
  EXPECT_LE(brute.exact_controllable, e.sales.controllable + e.sales.spread + 1e-9) << what;
}

TEST(EvaluationSales, TreeEqualsBruteForceAndTheExactExpectationsLieWithinTheSpread) {
  TinyGameSpec specs[] = {{2, 2, 2, 0, 2, 1, 3, true, false},
                          {3, 2, 2, 1, 2, 1, 3, false, true},
                          {2, 3, 2, 0, 1, 2, 3, true, false},
                          {2, 2, 3, 0, 2, 0, 2, false, false}};
  specs[2].random_battery = true;
  double widest_gap = 0;  // of the exact surplus above the path-mean one
  for (std::uint64_t seed = 1; seed <= 4; ++seed)
    for (const TinyGameSpec& spec : specs) {
      const Scenario s = testing::tiny_scenario(seed, spec);
      const StorageGame game(s);
      const Policy policy = testing::random_policy(game, seed + 300);
      const testing::BruteForceValues brute = testing::brute_force_values(s, game, policy);
      const ProfileEvaluation tree = evaluate_path_tree(game, policy, false).evaluation;
      expect_sales_of_brute_force(tree, brute, "tree, seed " + std::to_string(seed));
      EXPECT_FALSE(tree.sales_standard_errors);
      widest_gap = std::max(widest_gap, brute.exact_surplus - tree.sales.surplus);
      // controllable − surplus = E[Σ_t D_t − e_t]
      double load = 0;
      for (const StageExpectation& x : tree.stages) load += x.probability * (x.total_demand - x.e);
      EXPECT_NEAR(tree.sales.controllable - tree.sales.surplus, load, 1e-9);
    }
  // The users' randomness matters: the path mean is not the exact expectation.
  EXPECT_GT(widest_gap, 1e-3);
}

TEST(EvaluationSales, LatticeEqualsBruteForceWhenItIsExact) {
  const TinyGameSpec specs[] = {
      {2, 2, 2, 0, 2, 1, 3, true, false}, {3, 3, 2, 0, 2, 1, 3, false, true}, {2, 2, 3, 1, 2, 2, 4, true, false}};
  for (std::uint64_t seed = 1; seed <= 4; ++seed)
    for (const TinyGameSpec& spec : specs) {
      const Scenario s = testing::tiny_scenario(seed, spec);
      const StorageGame game(s);
      const Policy policy = stage_only_policy(game, seed + 400);
      ASSERT_TRUE(demands_depend_only_on_stage(game, policy));
      const testing::BruteForceValues brute = testing::brute_force_values(s, game, policy);
      const ProfileEvaluation lattice = evaluate_lattice(game, policy);
      expect_sales_of_brute_force(lattice, brute, "lattice, seed " + std::to_string(seed));
      const ProfileEvaluation tree = evaluate_path_tree(game, policy, false).evaluation;
      // sd = √Var: a variance of 0 rounded to ±1e-16 (a difference of moments) moves it by 1e-8.
      EXPECT_NEAR(lattice.sales.spread, tree.sales.spread, 1e-7);
    }
}

TEST(EvaluationSales, MonteCarloEqualsBruteForceWithinItsStandardErrors) {
  const TinyGameSpec spec{2, 3, 2, 0, 2, 1, 3, true, false};
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s);
    const Policy policy = testing::random_policy(game, seed + 500);
    const testing::BruteForceValues brute = testing::brute_force_values(s, game, policy);
    const ProfileEvaluation mc = evaluate_monte_carlo(game, policy, 4000, seed);
    ASSERT_TRUE(mc.sales_standard_errors);
    const SalesTotals& se = *mc.sales_standard_errors;
    EXPECT_GT(se.revenue, 0);
    EXPECT_NEAR(mc.sales.revenue, brute.revenue, 4 * se.revenue);
    EXPECT_NEAR(mc.sales.surplus, brute.surplus, 4 * se.surplus + 1e-12);
    EXPECT_NEAR(mc.sales.controllable, brute.controllable, 4 * se.controllable + 1e-12);
  }
}

// A game too large to enumerate (6 users, 6 stages, 3 levels): lattice = tree exactly on a
// stage-only policy, Monte Carlo within 4 standard errors of the tree on a random one.
TEST(EvaluationSales, LatticeTreeAndMonteCarloAgreeOnASmallGame) {
  const Scenario s = testing::tiny_scenario(7, {6, 6, 3, 0, 3, 2, 5, true, true});
  const StorageGame game(s);
  const Policy stage_only = stage_only_policy(game, 8);
  const ProfileEvaluation lattice = evaluate_lattice(game, stage_only);
  const ProfileEvaluation exact = evaluate_path_tree(game, stage_only, false).evaluation;
  EXPECT_NEAR(lattice.sales.revenue, exact.sales.revenue, 1e-9);
  EXPECT_NEAR(lattice.sales.surplus, exact.sales.surplus, 1e-9);
  EXPECT_NEAR(lattice.sales.controllable, exact.sales.controllable, 1e-9);
  EXPECT_NEAR(lattice.sales.spread, exact.sales.spread, 1e-7);

  const Policy policy = testing::random_policy(game, 9);
  const ProfileEvaluation tree = evaluate_path_tree(game, policy, false).evaluation;
  const ProfileEvaluation mc = evaluate_monte_carlo(game, policy, 4000, 10);
  const SalesTotals& se = *mc.sales_standard_errors;
  EXPECT_NEAR(mc.sales.revenue, tree.sales.revenue, 4 * se.revenue);
  EXPECT_NEAR(mc.sales.surplus, tree.sales.surplus, 4 * se.surplus + 1e-12);
  EXPECT_NEAR(mc.sales.controllable, tree.sales.controllable, 4 * se.controllable + 1e-12);
  EXPECT_NEAR(mc.sales.spread, tree.sales.spread, 4 * se.spread + 1e-12);
  EXPECT_GT(tree.sales.surplus + tree.sales.controllable, 0);
}

/// Each class's bill against the brute force's bill of each of its users, and the bills summed
/// over the users against the revenue E[Σ_t P·D] (every user's bill adds up to it).
void expect_bills_of_brute_force(const StorageGame& game, const ProfileEvaluation& e,
                                 const testing::BruteForceValues& brute, const std::string& what) {
  ASSERT_EQ(e.bills.size(), game.classes()) << what;
  const std::vector<std::uint32_t> of = game.user_classes();
  double sum = 0;
  for (std::size_t j = 0; j < game.users(); ++j) {
    EXPECT_NEAR(e.bills[of[j]], brute.bills[j], 1e-9) << what << ", user " << j;
    sum += brute.bills[j];
  }
  EXPECT_NEAR(sum, brute.revenue, 1e-9) << what;
}

// Issue 21 §3 on the storage game: each class's expected bill E[Σ_t P^t·d_i^t], exact in the tree
// (and the lattice where it is exact) against the enumeration of every joint outcome, Monte Carlo
// within its standard errors, and Σ_i count_i·bill_i = the revenue in every method.
TEST(EvaluationBills, EqualBruteForceInEveryMethodAndSumToTheRevenue) {
  const TinyGameSpec specs[] = {
      {2, 2, 2, 0, 2, 1, 3, true, false}, {3, 2, 2, 1, 2, 1, 3, false, true}, {2, 2, 3, 0, 2, 0, 2, false, false}};
  double widest_error = 0;  // some bill varies with the path: Monte Carlo's check is not vacuous
  for (std::uint64_t seed = 1; seed <= 3; ++seed)
    for (const TinyGameSpec& spec : specs) {
      const Scenario s = testing::tiny_scenario(seed, spec);
      const StorageGame game(s);
      const std::string what = "seed " + std::to_string(seed);
      const Policy policy = testing::random_policy(game, seed + 600);
      const ProfileEvaluation tree = evaluate_path_tree(game, policy, false).evaluation;
      expect_bills_of_brute_force(game, tree, testing::brute_force_values(s, game, policy), "tree, " + what);
      EXPECT_TRUE(tree.bill_standard_errors.empty());

      const Policy stage_only = stage_only_policy(game, seed + 700);
      expect_bills_of_brute_force(game, evaluate_lattice(game, stage_only),
                                  testing::brute_force_values(s, game, stage_only), "lattice, " + what);

      const ProfileEvaluation mc = evaluate_monte_carlo(game, policy, 4000, seed);
      ASSERT_EQ(mc.bill_standard_errors.size(), game.classes());
      double sum = 0;
      for (std::size_t i = 0; i < game.classes(); ++i) {
        widest_error = std::max(widest_error, mc.bill_standard_errors[i]);
        EXPECT_NEAR(mc.bills[i], tree.bills[i], 4 * mc.bill_standard_errors[i] + 1e-12) << what;
        sum += game.weight(i) * mc.bills[i];
      }
      EXPECT_NEAR(sum, mc.sales.revenue, 1e-9 * std::max(1.0, mc.sales.revenue)) << what;  // path by path
    }
  EXPECT_GT(widest_error, 1e-3);
}

}  // namespace
}  // namespace smg
