#include "smg/storage_game/nash_conv.hpp"

#include <gtest/gtest.h>

#include "cli_runner.hpp"
#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/io/scenario_file.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

TEST(NashConv, LiftedDemandGameEquilibriumIsAnEquilibriumOfExample2) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  const StorageGame game(s);
  const DemandGameSolution g2 = DemandGameSolver(s).solve(s.pricing, {});
  const Policy lifted = Policy::from_pure(game, lifted_policy(game, s.users, g2.demands));
  NashConvOptions tree, markov;
  tree.best_response = BestResponseClass::HistoryTree;
  markov.best_response = BestResponseClass::MarkovMdp;
  const NashConvResult exact = nash_conv(game, lifted, tree);
  EXPECT_EQ(exact.method, BestResponseClass::HistoryTree);
  EXPECT_TRUE(exact.certificate);
  EXPECT_LE(exact.mean_per_user, 1e-9);
  EXPECT_GE(exact.mean_per_user, -1e-12);
  const NashConvResult mdp = nash_conv(game, lifted, markov);
  EXPECT_TRUE(mdp.certificate);  // lifted demands depend on (t, e) only
  EXPECT_LE(std::abs(mdp.mean_per_user), 1e-9);
  const NashConvResult streaming = lifted_policy_nashconv(game, s.users, g2, true);
  EXPECT_LE(std::abs(streaming.mean_per_user), 1e-9);
  for (std::size_t i = 0; i < game.classes(); ++i) {
    EXPECT_NEAR(streaming.values[i], exact.values[i], 1e-9);
    EXPECT_NEAR(streaming.values[i], g2.values[i], 1e-9);  // the G2 value V̂_i
    EXPECT_NEAR(streaming.best_response_values[i], exact.best_response_values[i], 1e-9);
  }
}

TEST(NashConv, UniformPolicyIsNotAnEquilibrium) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  const StorageGame game(s);
  const NashConvResult r = nash_conv(game, Policy::uniform(game));
  EXPECT_EQ(r.method, BestResponseClass::HistoryTree);  // 39 nodes
  EXPECT_GT(r.mean_per_user, 0.1);
  NashConvOptions markov;
  markov.best_response = BestResponseClass::MarkovMdp;
  const NashConvResult m = nash_conv(game, Policy::uniform(game), markov);
  EXPECT_FALSE(m.certificate);  // uniform demand marginals depend on b
  EXPECT_GT(m.mean_per_user, 0.1);
  NashConvOptions small;
  small.node_limit = 10;
  EXPECT_EQ(nash_conv(game, Policy::uniform(game), small).method, BestResponseClass::MarkovMdp);
}

TEST(NashConv, IsNonNegativeAndHistoryBoundsMarkovOnRandomProfiles) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Scenario s = testing::tiny_scenario(seed, {3, 3, 3, 0, 2, 2, 4, seed % 2 == 0, seed % 3 == 0});
    const StorageGame game(s);
    const Policy p = testing::random_policy(game, seed);
    const NashConvResult r = nash_conv(game, p);
    EXPECT_GE(r.mean_per_user, 0);
    for (std::size_t i = 0; i < game.classes(); ++i) EXPECT_GE(r.best_response_values[i], r.values[i] - 1e-12);
    NashConvOptions markov;
    markov.best_response = BestResponseClass::MarkovMdp;
    const NashConvResult m = nash_conv(game, p, markov);
    for (std::size_t i = 0; i < game.classes(); ++i) EXPECT_GE(m.best_response_values[i], m.values[i] - 1e-12);
  }
}

TEST(NashConv, StreamingLiftedNashConvEqualsTheGeneralOneWithInitialStorage) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Scenario s = testing::tiny_scenario(seed, {3, 3, 3, 0, 2, 2, 4, false, seed % 2 == 0});
    const StorageGame game(s);
    const DemandGameSolution g2 = DemandGameSolver(s).solve(s.pricing, {});
    const Policy lifted = Policy::from_pure(game, lifted_policy(game, s.users, g2.demands));
    const NashConvResult tree = nash_conv(game, lifted);
    const NashConvResult streaming = lifted_policy_nashconv(game, s.users, g2, true);
    EXPECT_LE(tree.mean_per_user, 1e-9);
    for (std::size_t i = 0; i < game.classes(); ++i) {
      EXPECT_NEAR(streaming.values[i], tree.values[i], 1e-9);
      EXPECT_NEAR(streaming.best_response_values[i], tree.best_response_values[i], 1e-9);
    }
  }
}

}  // namespace
}  // namespace smg
