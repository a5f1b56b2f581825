#include "smg/storage_game/nash_conv.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cli_runner.hpp"
#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/util/error.hpp"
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

namespace smg {
namespace {

// Linear users with battery physics and own generation inside the documented G2 conditions:
// batteries with losses, limits or costs start empty, users with a battery own whole-unit
// generation, users without one any generation (its fraction is curtailed), and
// cmax ≥ dmax + bmax + ĝ. Users alternate between the three.
Scenario lifting_scenario(std::uint64_t seed) {
  testing::TinyGameSpec spec{4, 3, 2, 0, 2, 2, 5, false, seed % 2 == 0};
  Scenario s = testing::tiny_scenario(seed, spec);
  Rng rng(seed + 9);
  std::vector<UserGroup> groups;
  for (std::size_t i = 0; i < 4; ++i) {
    UserGroup g;
    g.key = "users[" + std::to_string(i) + "]";
    g.theta = {0.6 + rng.uniform01()};
    g.dmax = 2;
    if (i % 2 == 0) {  // a lossy, costly, rate-limited battery, starting empty, whole-unit PV
      g.bmax = 2;
      g.physics = testing::random_physics(rng, 0);
      g.physics.generation = {static_cast<double>(i / 2), 1, 0};
      g.cmax = 2 + 2 + 1;
    } else if (i == 1) {  // no battery, fractional PV
      g.physics.generation_share = 0.25;
      g.cmax = 2 + 3;
    } else {  // ideal battery starting full
      g.bmax = 1;
      g.initial_storage = 1;
      g.cmax = 3;
    }
    groups.push_back(g);
  }
  s.users = Population::from_groups(groups);
  s.validate();
  return s;
}

TEST(NashConv, LiftedEquilibriumStaysAnEquilibriumWithBatteryPhysicsAndOwnGeneration) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario s = lifting_scenario(seed);
    ASSERT_NO_THROW(require_demand_game(s.users, s.chain));
    const StorageGame game(s);
    const DemandGameSolution g2 = DemandGameSolver(s).solve(s.pricing, {});
    const Policy lifted = Policy::from_pure(game, lifted_policy(game, s.users, g2.demands));
    const NashConvResult tree = nash_conv(game, lifted);  // history tree: exact, a certificate
    EXPECT_EQ(tree.method, BestResponseClass::HistoryTree);
    EXPECT_LE(tree.mean_per_user, 1e-9);
    EXPECT_GE(tree.mean_per_user, -1e-12);
    const NashConvResult streaming = lifted_policy_nashconv(game, s.users, g2, true);
    EXPECT_LE(std::abs(streaming.mean_per_user), 1e-9);
    // G1 values: the G2 value plus θ·(b¹ + E[Σ_t ⌊g^t⌋]) (initial storage and own generation
    // consumed at once).
    const std::vector<double> reach = s.chain.reach_probabilities();
    const testing::BruteForceValues brute = testing::brute_force_values(s, game, lifted);
    for (std::size_t i = 0; i < game.classes(); ++i) {
      double generation = s.users.initial_storage[i];
      for (int t = 0; t < game.stages(); ++t)
        for (int l = 0; l < game.levels(); ++l)
          generation += reach[static_cast<std::size_t>(t * game.levels() + l)] *
                        std::floor(testing::reference_generation(s.users.storage_physics(i), t, s.chain.energy(t, l)));
      EXPECT_NEAR(tree.values[i], g2.values[i] + s.users.theta[i] * generation, 1e-9) << "user " << i;
      EXPECT_NEAR(brute.values[i], tree.values[i], 1e-9);
      EXPECT_NEAR(streaming.values[i], tree.values[i], 1e-9);
      EXPECT_NEAR(streaming.best_response_values[i], tree.best_response_values[i], 1e-9);
    }
  }
}

std::string refusal(const Scenario& s) {
  try {
    require_demand_game(s.users, s.chain);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(NashConv, DemandGameRefusesWhatDoesNotLift) {
  Scenario s = lifting_scenario(1);
  std::vector<UserGroup> groups(1);
  UserGroup& g = groups[0];
  g.key = "users[0]", g.theta = {1.5}, g.dmax = 2, g.bmax = 2, g.cmax = 4;
  auto with = [&](const UserGroup& group) {
    Scenario t = s;
    t.users = Population::from_groups({group});
    t.validate();
    return t;
  };
  UserGroup full = g;
  full.initial_storage = 1;
  full.physics.discharge_efficiency = 0.9;
  EXPECT_NE(refusal(with(full))
                .find("user 1 has a battery with losses, rate limits or costs and initial storage "
                      "b¹ = 1; the demand game G2 applies to such a battery only when it starts empty"),
            std::string::npos)
      << refusal(with(full));
  UserGroup fractional = g;
  fractional.physics.generation_share = 0.1;
  EXPECT_NE(refusal(with(fractional)).find("user 1 has a battery and own generation"), std::string::npos)
      << refusal(with(fractional));
  UserGroup crowded = g;
  crowded.physics.generation = {1, 2, 1};
  EXPECT_NE(refusal(with(crowded)).find("user 1 has cmax = 4 < dmax + bmax + ĝ = 2 + 2 + 2"), std::string::npos)
      << refusal(with(crowded));
  UserGroup ok = g;
  ok.physics.generation = {1, 2, 0};
  ok.cmax = 6;
  EXPECT_EQ(refusal(with(ok)), "");
}

// Why cmax ≥ dmax + bmax + ĝ is needed: a user whose own generation fills its consumption
// should buy less than G2 says; lifting G2's demands anyway is not an equilibrium of G1.
TEST(NashConv, OwnGenerationBeyondCmaxBreaksTheLiftedEquilibrium) {
  Scenario s = lifting_scenario(2);
  UserGroup g;
  g.key = "users[0]", g.count = 2, g.theta = {1.5}, g.dmax = 2, g.cmax = 2;
  g.physics.generation = {2, 2, 2};
  s.users = Population::from_groups({g});
  s.validate();
  EXPECT_NE(refusal(s).find("cmax = 2 < dmax + bmax + ĝ = 2 + 0 + 2"), std::string::npos) << refusal(s);
  const StorageGame game(s);
  const DemandGameSolution g2 = DemandGameSolver(s).solve(s.pricing, {});
  PurePolicy p;  // G2's demands; consumption what cmax allows, the rest curtailed
  p.action.resize(game.states());
  bool buys = false;
  for (int t = 0; t < game.stages(); ++t)
    for (int l = 0; l < game.levels(); ++l) {
      const std::int32_t d = g2.demands(static_cast<std::size_t>(t * game.levels() + l), 0);
      buys = buys || d > 0;
      const int k = find_action(game, 0, t, l, 0, d, 2);
      ASSERT_GE(k, 0);
      p.action[game.state_index(0, t, l, 0)] = k;
    }
  ASSERT_TRUE(buys);
  EXPECT_GT(nash_conv(game, Policy::from_pure(game, p)).mean_per_user, 0.01);
}

}  // namespace
}  // namespace smg
