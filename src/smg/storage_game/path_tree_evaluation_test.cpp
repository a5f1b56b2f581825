#include "smg/storage_game/path_tree_evaluation.hpp"

#include <gtest/gtest.h>

#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/mdp_best_response.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/util/error.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

using testing::TinyGameSpec;

TEST(PathTreeEvaluation, EqualsBruteForceEnumerationOfJointOutcomes) {
  const TinyGameSpec specs[] = {{2, 2, 2, 0, 2, 1, 3, true, false},
                                {3, 2, 2, 1, 2, 1, 3, true, true},
                                {2, 3, 2, 0, 1, 2, 2, false, false},
                                {1, 3, 3, 0, 2, 2, 4, true, true},
                                {2, 2, 3, 0, 1, 0, 1, false, true}};
  for (std::uint64_t seed = 1; seed <= 5; ++seed)
    for (const TinyGameSpec& spec : specs) {
      const Scenario s = testing::tiny_scenario(seed, spec);
      const StorageGame game(s);
      const Policy policy = testing::random_policy(game, seed + 100);
      const testing::BruteForceValues brute = testing::brute_force_values(s, game, policy);
      const PathTreeResult tree = evaluate_path_tree(game, policy, false);
      ASSERT_EQ(tree.evaluation.values.size(), game.classes());
      for (std::size_t i = 0; i < game.classes(); ++i)
        EXPECT_NEAR(tree.evaluation.values[i], brute.values[i], 1e-9) << "seed " << seed;
      ASSERT_TRUE(tree.evaluation.leader_payoff);
      EXPECT_NEAR(*tree.evaluation.leader_payoff, brute.leader, 1e-9);
      double mass = 0;
      for (const StageExpectation& e : tree.evaluation.stages) mass += e.probability;
      EXPECT_NEAR(mass, game.stages(), 1e-12);  // every stage's reach sums to 1
    }
}

// Random battery physics (losses, limits, costs, own generation) make b' a lottery: the tree
// carries it exactly, as an enumeration of every joint outcome including every user's
// lottery draw confirms.
TEST(PathTreeEvaluation, EqualsBruteForceWithRandomBatteryTransitions) {
  TinyGameSpec specs[] = {{2, 2, 2, 0, 2, 2, 4, true, false},
                          {3, 2, 2, 1, 2, 1, 3, true, true},
                          {2, 3, 2, 0, 1, 2, 3, false, false},
                          {2, 2, 3, 0, 2, 0, 3, true, true}};
  for (TinyGameSpec& spec : specs) spec.random_battery = true;
  for (std::uint64_t seed = 1; seed <= 4; ++seed)
    for (const TinyGameSpec& spec : specs) {
      const Scenario s = testing::tiny_scenario(seed, spec);
      const StorageGame game(s);
      const Policy policy = testing::random_policy(game, seed + 200);
      const testing::BruteForceValues brute = testing::brute_force_values(s, game, policy);
      const PathTreeResult tree = evaluate_path_tree(game, policy, false);
      for (std::size_t i = 0; i < game.users(); ++i)
        EXPECT_NEAR(tree.evaluation.values[i], brute.values[i], 1e-9) << "seed " << seed;
      EXPECT_NEAR(*tree.evaluation.leader_payoff, brute.leader, 1e-9);
    }
}

// Without best responses the walk took a reference to others_[t] of an empty vector
// (UBSan: reference binding to null pointer; an abort under _GLIBCXX_ASSERTIONS), which
// the sanitizer build of this test catches.
TEST(PathTreeEvaluation, WithAndWithoutBestResponsesGiveTheSameEvaluation) {
  const Scenario s = testing::tiny_scenario(7, {2, 3, 2, 0, 2, 1, 3, true, false});
  const StorageGame game(s);
  const Policy policy = testing::random_policy(game, 8);
  const PathTreeResult plain = evaluate_path_tree(game, policy, false), with = evaluate_path_tree(game, policy, true);
  EXPECT_TRUE(plain.best_response_values.empty());
  EXPECT_EQ(plain.evaluation.values, with.evaluation.values);
  EXPECT_EQ(plain.evaluation.nodes, with.evaluation.nodes);
}

TEST(PathTreeEvaluation, NodeLimitIsEnforced) {
  const Scenario s = testing::tiny_scenario(3, {2, 3, 2, 0, 2, 1, 3, true, false});
  const StorageGame game(s);
  EXPECT_EQ(game.tree_nodes(1000), 2u + 4u + 8u);
  EXPECT_THROW(evaluate_path_tree(game, Policy::uniform(game), false, 13), Error);
  EXPECT_NO_THROW(evaluate_path_tree(game, Policy::uniform(game), false, 14));
}

TEST(MonteCarloEvaluation, AgreesWithTheTreeWithinFourStandardErrors) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    TinyGameSpec spec{3, 4, 3, 0, 2, 2, 4, true, false};
    spec.random_battery = seed > 4;  // random transitions too
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s);
    const Policy policy = testing::random_policy(game, seed + 7);
    const ProfileEvaluation exact = evaluate_path_tree(game, policy, false).evaluation;
    const ProfileEvaluation mc = evaluate_monte_carlo(game, policy, 4000, seed);
    EXPECT_FALSE(mc.exact);
    for (std::size_t i = 0; i < game.classes(); ++i) {
      EXPECT_GT(mc.value_standard_errors[i], 0);
      EXPECT_LE(std::abs(mc.values[i] - exact.values[i]), 4 * mc.value_standard_errors[i])
          << "user " << i << " seed " << seed;
    }
    EXPECT_LE(std::abs(*mc.leader_payoff - *exact.leader_payoff), 4 * *mc.leader_standard_error);
    // Same seed, same numbers.
    EXPECT_EQ(evaluate_monte_carlo(game, policy, 500, 9).values, evaluate_monte_carlo(game, policy, 500, 9).values);
  }
}

// A policy whose demand distribution at (t, l) is the same at every storage level.
Policy stage_only_demands(const StorageGame& game, std::uint64_t seed) {
  Rng rng(seed);
  Policy p;
  p.probability.assign(game.probabilities(), 0.0);
  for (std::size_t i = 0; i < game.classes(); ++i)
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l) {
        std::vector<double> marginal;
        double sum = 0;
        for (int d = game.dmin(i); d <= game.dmax(i); ++d) sum += marginal.emplace_back(rng.uniform01());
        for (int b = 0; b < game.storage_levels(i); ++b)
          for (int d = game.dmin(i); d <= game.dmax(i); ++d) {
            std::vector<int> ks;  // feasible c for this d, split at random
            for (int k = 0; k < game.action_count(i, t, l, b); ++k)
              if (game.action(i, t, l, b, k).demand == d) ks.push_back(k);
            std::vector<double> w;
            double wsum = 0;
            for (std::size_t j = 0; j < ks.size(); ++j) wsum += w.emplace_back(rng.uniform01());
            for (std::size_t j = 0; j < ks.size(); ++j)
              p.probability[game.probability_index(i, t, l, b) + static_cast<std::size_t>(ks[j])] =
                  marginal[static_cast<std::size_t>(d - game.dmin(i))] / sum * w[j] / wsum;
          }
      }
  return p;
}

TEST(LatticeEvaluation, EqualsTheTreeWhenDemandsDependOnlyOnTheStage) {
  for (std::uint64_t seed = 1; seed <= 9; ++seed) {
    TinyGameSpec spec{3, 3, 3, 0, 2, 2, 4, true, seed % 2 == 0};
    spec.random_battery = seed > 6;  // random transitions too
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s);
    const Policy policy = stage_only_demands(game, seed);
    ASSERT_TRUE(demands_depend_only_on_stage(game, policy));
    const ProfileEvaluation lattice = evaluate_lattice(game, policy);
    const ProfileEvaluation tree = evaluate_path_tree(game, policy, false).evaluation;
    EXPECT_TRUE(lattice.exact);
    for (std::size_t i = 0; i < game.classes(); ++i) EXPECT_NEAR(lattice.values[i], tree.values[i], 1e-9);
    EXPECT_NEAR(*lattice.leader_payoff, *tree.leader_payoff, 1e-9);
    for (std::size_t k = 0; k < tree.stages.size(); ++k) {
      EXPECT_NEAR(lattice.stages[k].total_demand, tree.stages[k].total_demand, 1e-9);
      EXPECT_NEAR(lattice.stages[k].price, tree.stages[k].price, 1e-9);
    }
    // A general mixed policy makes demands depend on b: Auto then uses the tree.
    const Policy mixed = testing::random_policy(game, seed);
    EXPECT_FALSE(demands_depend_only_on_stage(game, mixed));
    EXPECT_EQ(evaluate_profile(game, mixed).method, EvaluationMethod::PathTree);
    EXPECT_EQ(evaluate_profile(game, policy).method, EvaluationMethod::Lattice);
    EvaluationOptions mc;
    mc.node_limit = 2;  // every path of 3 stages has 3 nodes
    EXPECT_EQ(evaluate_profile(game, mixed, mc).method, EvaluationMethod::MonteCarlo);
  }
}

// Replaces user i's strategy in `policy` by a pure one (local actions in state order).
Policy with_deviation(const StorageGame& game, Policy policy, std::size_t i, const std::vector<std::int32_t>& actions) {
  for (int t = 0; t < game.stages(); ++t)
    for (int l = 0; l < game.levels(); ++l)
      for (int b = 0; b < game.storage_levels(i); ++b) {
        double* pi = policy.probability.data() + game.probability_index(i, t, l, b);
        std::fill_n(pi, game.action_count(i, t, l, b), 0.0);
        pi[actions[static_cast<std::size_t>((t * game.levels() + l) * game.storage_levels(i) + b)]] = 1;
      }
  return policy;
}

TEST(PathTreeBestResponse, BoundsEveryPurePmsDeviation) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Scenario s = testing::tiny_scenario(seed, {2, 2, 2, 0, 1, 1, 2, true, false});
    const StorageGame game(s);
    const Policy policy = testing::random_policy(game, seed + 50);
    const PathTreeResult tree = evaluate_path_tree(game, policy, true);
    const std::size_t i = 0;
    const int B = game.storage_levels(i);
    const std::size_t states = static_cast<std::size_t>(game.stages() * game.levels() * B);
    std::vector<std::int32_t> actions(states, 0);
    double best = -1e300;
    for (;;) {  // every pure PMS of user 0
      best = std::max(best,
                      evaluate_path_tree(game, with_deviation(game, policy, i, actions), false).evaluation.values[i]);
      std::size_t j = 0;
      for (; j < states; ++j) {
        const int b = static_cast<int>(j % static_cast<std::size_t>(B));
        const int t = static_cast<int>(j) / (game.levels() * B), l = static_cast<int>(j) / B % game.levels();
        if (++actions[j] < game.action_count(i, t, l, b)) break;
        actions[j] = 0;
      }
      if (j == states) break;
    }
    EXPECT_GE(tree.best_response_values[i], best - 1e-12);
    EXPECT_GE(tree.best_response_values[i], tree.evaluation.values[i] - 1e-12);
  }
}

// The history-tree best response is the best strategy that may use the whole renewable path
// and the own storage level: against a brute-force search over all such pure strategies of
// user 0 (each evaluated by enumerating every joint outcome, lotteries included).
TEST(PathTreeBestResponse, EqualsTheBestHistoryStrategyWithRandomTransitions) {
  std::size_t searched = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    TinyGameSpec spec{2, 2, 2, 0, 1, 1, 2, true, false};
    spec.random_battery = true;
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s, UserClasses::PerUser);
    const Policy policy = testing::random_policy(game, seed + 70);
    const PathTreeResult tree = evaluate_path_tree(game, policy, true);
    // Decision points of user 0: (l¹, b¹) at t = 1, (l¹, l², b) at t = 2.
    const int L = game.levels(), B = game.storage_levels(0);
    struct Point {
      std::vector<int> path;
      int b;
    };
    std::vector<Point> points;
    for (int l1 = 0; l1 < L; ++l1) points.push_back({{l1}, game.initial_storage(0)});
    for (int l1 = 0; l1 < L; ++l1)
      for (int l2 = 0; l2 < L; ++l2)
        for (int b = 0; b < B; ++b) points.push_back({{l1, l2}, b});
    auto count_at = [&](const Point& p) {
      const int t = static_cast<int>(p.path.size()) - 1;
      return game.action_count(0, t, p.path.back(), p.b);
    };
    std::vector<int> choice(points.size(), 0);
    const testing::HistoryStrategy strategy = [&](const std::vector<int>& path, int b) {
      for (std::size_t j = 0; j < points.size(); ++j)
        if (points[j].path == path && points[j].b == b) return choice[j];
      throw std::logic_error("no decision point");
    };
    double best = -1e300;
    for (;;) {
      best = std::max(best, testing::brute_force_values(s, game, policy, 0, strategy).values[0]);
      ++searched;
      std::size_t j = 0;
      for (; j < points.size(); ++j) {
        if (++choice[j] < count_at(points[j])) break;
        choice[j] = 0;
      }
      if (j == points.size()) break;
    }
    EXPECT_NEAR(tree.best_response_values[0], best, 1e-9) << "seed " << seed;
  }
  EXPECT_GT(searched, 1000u);
}

TEST(PathTreeBestResponse, IsNeverBelowTheMarkovBestResponse) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Scenario s = testing::tiny_scenario(seed, {3, 3, 3, 0, 2, 2, 4, seed % 2 == 1, seed % 3 == 0});
    const StorageGame game(s);
    const Policy policy = testing::random_policy(game, seed + 11);
    const PathTreeResult tree = evaluate_path_tree(game, policy, true);
    const LatticePass pass = lattice_pass(game, policy);
    for (std::size_t i = 0; i < game.classes(); ++i) {
      std::vector<double> belief;
      for (int k = 0; k < pass.stage_games; ++k) belief.push_back(pass.others_mean(i, k));
      std::vector<std::int32_t> actions(static_cast<std::size_t>(pass.stage_games * game.storage_levels(i)));
      MdpWorkspace work;
      mdp_best_response(game, i, belief.data(), actions.data(), work);
      const double markov =
          evaluate_path_tree(game, with_deviation(game, policy, i, actions), false).evaluation.values[i];
      EXPECT_GE(tree.best_response_values[i], markov - 1e-12) << "seed " << seed << " user " << i;
    }
  }
}

}  // namespace
}  // namespace smg
