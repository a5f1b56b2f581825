// Monte Carlo evaluation: the same numbers with any number of threads (blocks of paths with their own
// streams, summed in order), the chosen path count meets its target at the first batch that can, and
// bad options are refused by name. Agreement with the exact tree is in path_tree_evaluation_test.cpp.
#include "smg/storage_game/monte_carlo_evaluation.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/storage_game/path_tree_evaluation.hpp"
#include "smg/util/error.hpp"
#include "storage_test_games.hpp"
#include "threaded_processes.hpp"

namespace smg {
namespace {

/// Restores the number of OpenMP threads at the end of a scope.
struct Threads {
  explicit Threads(int n) : saved(omp_get_max_threads()) { omp_set_num_threads(n); }
  ~Threads() { omp_set_num_threads(saved); }
  int saved;
};

ProfileEvaluation with_threads(int threads, const StorageGame& game, const Policy& policy, const EvaluationOptions& o) {
  const Threads scope(threads);
  return evaluate_monte_carlo(game, policy, o);
}

void expect_identical(const ProfileEvaluation& a, const ProfileEvaluation& b) {
  EXPECT_EQ(a.nodes, b.nodes);
  EXPECT_EQ(a.values, b.values);
  EXPECT_EQ(a.value_standard_errors, b.value_standard_errors);
  EXPECT_EQ(a.leader_payoff, b.leader_payoff);
  EXPECT_EQ(a.leader_standard_error, b.leader_standard_error);
  EXPECT_EQ(a.sales.revenue, b.sales.revenue);
  EXPECT_EQ(a.sales.surplus, b.sales.surplus);
  EXPECT_EQ(a.sales_standard_errors->controllable, b.sales_standard_errors->controllable);
  ASSERT_EQ(a.stages.size(), b.stages.size());
  for (std::size_t s = 0; s < a.stages.size(); ++s) {
    EXPECT_EQ(a.stages[s].total_demand, b.stages[s].total_demand);
    EXPECT_EQ(a.stages[s].price, b.stages[s].price);
  }
}

TEST(MonteCarloEvaluation, GivesTheSameNumbersWithOneOrFourThreads) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const Scenario s = testing::tiny_scenario(seed, {3, 4, 3, 0, 2, 2, 4, true, false});
    const StorageGame game(s);
    const Policy policy = testing::random_policy(game, seed + 7);
    for (const std::int64_t samples : {std::int64_t{2}, std::int64_t{63}, std::int64_t{1000}, std::int64_t{0}}) {
      EvaluationOptions o;
      o.samples = samples;
      o.seed = seed;
      const ProfileEvaluation one = with_threads(1, game, policy, o);
      expect_identical(one, with_threads(4, game, policy, o));
      if (samples > 0) {
        EXPECT_EQ(one.nodes, static_cast<std::uint64_t>(samples));
      }
      // Another seed draws other paths.
      o.seed = seed + 100;
      EXPECT_NE(with_threads(2, game, policy, o).values, one.values);
    }
  }
}

TEST(MonteCarloEvaluation, ChosenCountStopsAtTheFirstBatchThatMeetsTheTarget) {
  const Scenario s = testing::tiny_scenario(5, {3, 4, 3, 0, 2, 2, 4, true, false});
  const StorageGame game(s);
  const Policy policy = testing::random_policy(game, 12);
  const ProfileEvaluation exact = evaluate_path_tree(game, policy, false).evaluation;
  for (const double target : {0.05, 0.01, 0.003}) {
    EvaluationOptions o;
    o.relative_error = target;
    o.max_samples = 1'000'000;
    o.seed = 3;
    const ProfileEvaluation e = evaluate_monte_carlo(game, policy, o);
    ASSERT_TRUE(e.sampling.chosen);
    EXPECT_TRUE(e.sampling.reached) << target;
    EXPECT_EQ(e.nodes % kMonteCarloBatch, 0u);
    ASSERT_TRUE(e.leader_payoff);
    EXPECT_LE(*e.leader_standard_error, target * std::abs(*e.leader_payoff));
    EXPECT_LE(std::abs(*e.leader_payoff - *exact.leader_payoff), 4 * *e.leader_standard_error) << target;
    // One batch fewer had not met it: capped there, the chosen count says "not reached", and draws the same
    // paths as the fixed count of that many (whichever rule counts them).
    if (e.nodes >= 2u * kMonteCarloBatch) {
      o.max_samples = static_cast<std::int64_t>(e.nodes) - kMonteCarloBatch;
      const ProfileEvaluation capped = evaluate_monte_carlo(game, policy, o);
      EXPECT_FALSE(capped.sampling.reached) << target;
      EXPECT_EQ(capped.nodes, e.nodes - kMonteCarloBatch);
      o.samples = o.max_samples;
      expect_identical(capped, evaluate_monte_carlo(game, policy, o));
    }
  }
}

TEST(MonteCarloEvaluation, ChosenCountStopsAtTheCapAndSaysSo) {
  const Scenario s = testing::tiny_scenario(5, {3, 4, 3, 0, 2, 2, 4, true, false});
  const StorageGame game(s);
  const Policy policy = testing::random_policy(game, 12);
  EvaluationOptions o;
  o.relative_error = 1e-9;
  o.max_samples = 300;  // not a multiple of the batch: the last batch is cut
  const ProfileEvaluation e = evaluate_monte_carlo(game, policy, o);
  EXPECT_TRUE(e.sampling.chosen);
  EXPECT_FALSE(e.sampling.reached);
  EXPECT_EQ(e.nodes, 300u);
}

TEST(MonteCarloEvaluation, BadOptionsAreRefusedByName) {
  const Scenario s = testing::tiny_scenario(1, {3, 4, 3, 0, 2, 2, 4, true, false});
  const StorageGame game(s);
  const Policy policy = Policy::uniform(game);
  const auto field_of = [&](EvaluationOptions o) {
    try {
      evaluate_monte_carlo(game, policy, o);
    } catch (const SettingsError& e) {
      return e.key();
    }
    return std::string("(accepted)");
  };
  EvaluationOptions o;
  o.samples = 1;
  EXPECT_EQ(field_of(o), "samples");
  o = {};
  o.samples = -5;
  EXPECT_EQ(field_of(o), "samples");
  for (const double bad : {0.0, -1e-3, 1.0, std::nan("")}) {
    o = {};
    o.relative_error = bad;
    EXPECT_EQ(field_of(o), "relative_error") << bad;
  }
  o = {};
  o.max_samples = 127;
  EXPECT_EQ(field_of(o), "max_samples");
}


// Each process evaluating its window of the classes (the windows of 1, 2, 3 processes) gives the
// whole game's evaluation and Markov NashConv bit for bit: the sums over classes continue
// across the processes in class order.
TEST(MonteCarloEvaluation, ProcessesEvaluatingTheirWindowsGiveTheWholeGamesBits) {
  const StorageGame game(testing::tiny_scenario(5, {23, 3, 3, 0, 2, 2, 3, false, false}));
  ASSERT_EQ(game.classes(), 23u);
  // A policy whose demand depends on the storage level (the lattice is not exact).
  Policy policy = Policy::uniform(game);
  Rng rng(9);
  for (double& p : policy.probability) p *= 0.5 + rng.uniform01();
  EvaluationOptions o;
  o.method = EvaluationMethod::MonteCarlo;
  o.samples = 150;
  o.seed = 4;
  const ProfileEvaluation whole = evaluate_profile(game, policy, o);
  NashConvOptions markov;
  markov.best_response = BestResponseClass::MarkovMdp;
  const NashConvResult whole_nc = nash_conv(game, policy, markov);
  const ProfileEvaluation whole_lattice = evaluate_lattice(game, policy);
  for (int R : {1, 2, 3}) {
    const ClassShards shards = shard_classes(game, R);
    std::vector<ProfileEvaluation> carlo(static_cast<std::size_t>(R)), lattice(static_cast<std::size_t>(R));
    std::vector<NashConvResult> nc(static_cast<std::size_t>(R));
    testing::run_as_processes(R, [&](int r) {
      const StorageGame w = game.window(shards.first(r), shards.last(r));
      const std::size_t from = shards.first(r) < game.classes() ? game.probability_index(shards.first(r), 0, 0, 0)
                                                                 : game.probabilities();
      Policy part;
      part.probability.assign(policy.probability.begin() + static_cast<std::ptrdiff_t>(from),
                              policy.probability.begin() + static_cast<std::ptrdiff_t>(from + w.probabilities()));
      const auto u = static_cast<std::size_t>(r);
      carlo[u] = evaluate_profile(w, part, o);
      EXPECT_EQ(carlo[u].values.size(), w.classes());
      share_class_evaluation(processes(), shards, carlo[u]);
      lattice[u] = evaluate_lattice(w, part);
      share_class_evaluation(processes(), shards, lattice[u]);
      nc[u] = nash_conv(w, part, markov);
    });
    for (std::size_t r = 0; r < static_cast<std::size_t>(R); ++r) {
      EXPECT_EQ(carlo[r].values, whole.values) << R << " processes";
      EXPECT_EQ(carlo[r].value_standard_errors, whole.value_standard_errors);
      EXPECT_EQ(carlo[r].bills, whole.bills);
      EXPECT_EQ(carlo[r].leader_payoff, whole.leader_payoff);
      EXPECT_EQ(carlo[r].sales.revenue, whole.sales.revenue);
      EXPECT_EQ(carlo[r].sales.spread, whole.sales.spread);
      EXPECT_EQ(carlo[r].nodes, whole.nodes);
      ASSERT_EQ(carlo[r].stages.size(), whole.stages.size());
      for (std::size_t s = 0; s < whole.stages.size(); ++s)
        EXPECT_EQ(carlo[r].stages[s].total_demand, whole.stages[s].total_demand);
      EXPECT_EQ(lattice[r].values, whole_lattice.values);
      EXPECT_EQ(lattice[r].exact, whole_lattice.exact);
      EXPECT_EQ(lattice[r].leader_payoff, whole_lattice.leader_payoff);
      EXPECT_EQ(nc[r].sum_over_users, whole_nc.sum_over_users);
      EXPECT_EQ(nc[r].mean_per_user, whole_nc.mean_per_user);
      EXPECT_EQ(nc[r].certificate, whole_nc.certificate);
    }
  }
}

}  // namespace
}  // namespace smg
