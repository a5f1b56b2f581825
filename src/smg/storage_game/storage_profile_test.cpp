#include "smg/storage_game/storage_profile.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>

#include "smg/storage_game/path_tree_evaluation.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

// Per class, t and level: the expectations by enumerating the member's own renewable path,
// actions and storage lotteries with the reference dynamics.
TEST(StorageProfile, EqualsAnEnumerationOfOneMembersOutcomes) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    testing::TinyGameSpec spec{3, 3, 2, 0, 2, 2, 4, true, seed % 2 == 0};
    spec.random_battery = true;
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s);
    const Policy policy = testing::random_policy(game, seed + 5);
    const ProfileEvaluation evaluation = evaluate_path_tree(game, policy, false).evaluation;
    const std::vector<StorageProfileRow> rows = storage_profile(game, policy, evaluation);
    ASSERT_EQ(rows.size(), game.classes() * static_cast<std::size_t>(game.stages() * game.levels()));
    const int L = game.levels();
    for (std::size_t i = 0; i < game.classes(); ++i) {
      const StoragePhysics& physics = s.users.storage_physics(game.first_user(i));
      // mass, soc, charge, discharge, lost, curtailed, cost per (t, l), unnormalised
      std::vector<std::array<double, 7>> sum(static_cast<std::size_t>(game.stages() * L), std::array<double, 7>{});
      std::function<void(int, int, int, double)> go = [&](int t, int l, int b, double p) {
        if (p == 0) return;
        const double e = s.chain.energy(t, l);
        const double* pi = policy.probability.data() + game.probability_index(i, t, l, b);
        std::array<double, 7>& acc = sum[static_cast<std::size_t>(t * L + l)];
        acc[0] += p, acc[1] += p * b;
        for (int k = 0; k < game.action_count(i, t, l, b); ++k) {
          const StorageAction a = game.action(i, t, l, b, k);
          const auto step = testing::reference_step(physics, b, spec.bmax, a.demand, a.consumption,
                                                    testing::reference_generation(physics, t, e));
          ASSERT_TRUE(step);
          const double q = p * pi[k];
          acc[2] += q * step->charged, acc[3] += q * step->delivered, acc[4] += q * step->lost;
          acc[5] += q * step->curtailed, acc[6] += q * step->cost;
          if (t + 1 == game.stages()) continue;
          const double low = std::floor(step->next + 1e-9), high = step->next - low > 1e-9 ? step->next - low : 0;
          for (int to = 0; to < L; ++to) {
            go(t + 1, to, static_cast<int>(low), q * (1 - high) * s.chain.transition(t, l, to));
            go(t + 1, to, static_cast<int>(low) + 1, q * high * s.chain.transition(t, l, to));
          }
        }
      };
      for (int l = 0; l < L; ++l) go(0, l, game.initial_storage(i), s.chain.initial()[l]);
      for (const StorageProfileRow& r : rows) {
        if (r.class_index != i) continue;
        const std::array<double, 7>& acc = sum[static_cast<std::size_t>(r.t * L + r.level)];
        EXPECT_NEAR(r.probability, acc[0], 1e-12);
        const double m = acc[0] > 0 ? acc[0] : 1;
        EXPECT_NEAR(r.soc, acc[1] / m, 1e-9);
        EXPECT_NEAR(r.charge, acc[2] / m, 1e-9);
        EXPECT_NEAR(r.discharge, acc[3] / m, 1e-9);
        EXPECT_NEAR(r.lost, acc[4] / m, 1e-9);
        EXPECT_NEAR(r.curtailed, acc[5] / m, 1e-9);
        EXPECT_NEAR(r.storage_cost, acc[6] / m, 1e-9);
        EXPECT_NEAR(r.loss_value, r.lost * evaluation.stages[static_cast<std::size_t>(r.t * L + r.level)].price, 1e-12);
      }
    }
  }
}

TEST(StorageProfile, IdealStorageLosesNothingAndClassesWithoutStorageHaveNoRows) {
  const Scenario s = testing::tiny_scenario(3, {2, 3, 2, 0, 2, 2, 4, true, false});
  const StorageGame game(s);
  const Policy policy = testing::random_policy(game, 4);
  const ProfileEvaluation evaluation = evaluate_path_tree(game, policy, false).evaluation;
  for (const StorageProfileRow& r : storage_profile(game, policy, evaluation)) {
    EXPECT_EQ(r.lost, 0);
    EXPECT_EQ(r.storage_cost, 0);
    EXPECT_EQ(r.curtailed, 0);
  }
  const Scenario none = testing::tiny_scenario(3, {2, 3, 2, 0, 2, 0, 2, true, false});
  const StorageGame flat(none);
  EXPECT_FALSE(has_storage_profile(flat));
  EXPECT_TRUE(
      storage_profile(flat, Policy::uniform(flat), evaluate_path_tree(flat, Policy::uniform(flat), false).evaluation)
          .empty());
}

}  // namespace
}  // namespace smg
