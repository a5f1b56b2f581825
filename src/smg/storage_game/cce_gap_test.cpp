#include "smg/storage_game/cce_gap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

std::vector<Policy> random_profiles(const StorageGame& game, std::uint64_t seed, std::size_t K) {
  std::vector<Policy> out;
  for (std::size_t k = 0; k < K; ++k) out.push_back(testing::random_policy(game, 1000 * seed + k));
  return out;
}

NashConvOptions with(BestResponseClass c) {
  NashConvOptions o;
  o.best_response = c;
  return o;
}

// The definition, without the linearity of docs/model.md 2.6: every pure history-dependent
// deviation σ of user u (its action at every reachable (path, b): ideal storage makes b at
// stage 2 a function of the stage-1 action) is played against every profile of the mixture
// explicitly (testing::brute_force_values enumerates every joint outcome); the best mean over
// the mixture minus the mean of the profiles' own values.
struct BruteForceGap {
  double deviation = -std::numeric_limits<double>::infinity();
  double value = 0;
};
BruteForceGap brute_force_gap(const Scenario& s, const StorageGame& game, const std::vector<Policy>& profiles,
                              std::size_t u) {
  const std::size_t c = game.user_classes()[u];
  const int L = game.levels(), b0 = s.users.initial_storage[u];
  BruteForceGap r;
  for (const Policy& p : profiles) r.value += testing::brute_force_values(s, game, p).values[u];
  r.value /= static_cast<double>(profiles.size());
  // Decision k0[l0] at stage 1, then k1[l0][l1] at stage 2 at the level it leads to.
  std::vector<int> k0(static_cast<std::size_t>(L), 0), b1(static_cast<std::size_t>(L), 0);
  std::vector<std::vector<int>> k1(static_cast<std::size_t>(L), std::vector<int>(static_cast<std::size_t>(L), 0));
  const testing::HistoryStrategy sigma = [&](const std::vector<int>& path, int b) {
    if (path.size() == 1) return k0[static_cast<std::size_t>(path[0])];
    EXPECT_EQ(b, b1[static_cast<std::size_t>(path[0])]);
    return k1[static_cast<std::size_t>(path[0])][static_cast<std::size_t>(path[1])];
  };
  std::size_t strategies = 0;
  std::function<void(int)> stage1 = [&](int l0) {
    if (l0 == L) {
      // Every stage-2 choice, mixed radix over (l0, l1).
      std::function<void(int)> stage2 = [&](int j) {
        if (j == L * L) {
          ++strategies;
          double mean = 0;
          for (const Policy& p : profiles) mean += testing::brute_force_values(s, game, p, u, sigma).values[u];
          r.deviation = std::max(r.deviation, mean / static_cast<double>(profiles.size()));
          return;
        }
        const int a = j / L, l1 = j % L;
        for (int k = 0; k < game.action_count(c, 1, l1, b1[static_cast<std::size_t>(a)]); ++k) {
          k1[static_cast<std::size_t>(a)][static_cast<std::size_t>(l1)] = k;
          stage2(j + 1);
        }
      };
      stage2(0);
      return;
    }
    for (int k = 0; k < game.action_count(c, 0, l0, b0); ++k) {
      k0[static_cast<std::size_t>(l0)] = k;
      const StorageAction a = game.action(c, 0, l0, b0, k);
      b1[static_cast<std::size_t>(l0)] = b0 + a.demand - a.consumption;
      stage1(l0 + 1);
    }
  };
  stage1(0);
  EXPECT_GT(strategies, 100u);
  return r;
}

TEST(CceGap, HistoryTreeGapEqualsBruteForceOnTwoUsersTwoStages) {
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    SCOPED_TRACE(seed);
    const Scenario s = testing::tiny_scenario(seed, {2, 2, 2, 0, 1, 1, 2, true, false});
    const StorageGame game(s);
    ASSERT_EQ(game.classes(), 2u);  // random utility tables: one user per class
    const std::vector<Policy> profiles = random_profiles(game, seed, 3);
    const CceGapResult r = cce_gap(game, profiles, with(BestResponseClass::HistoryTree));
    EXPECT_EQ(r.profiles, 3);
    EXPECT_TRUE(r.certificate);
    EXPECT_EQ(r.method_name(), "history tree (exact)");
    double sum = 0, largest = -1e300;
    for (std::size_t u = 0; u < 2; ++u) {
      const BruteForceGap b = brute_force_gap(s, game, profiles, u);
      const std::size_t c = game.user_classes()[u];
      EXPECT_NEAR(r.values[c], b.value, 1e-10) << u;
      EXPECT_NEAR(r.deviation_values[c], b.deviation, 1e-10) << u;
      sum += b.deviation - b.value;
      largest = std::max(largest, b.deviation - b.value);
    }
    EXPECT_NEAR(r.sum_over_users, sum, 1e-10);
    EXPECT_NEAR(r.mean_per_user, sum / 2, 1e-10);
    EXPECT_NEAR(r.max_per_user, largest, 1e-10);
  }
}

// K = 1: the mixture is the product profile, the CCE gap its NashConv, in both classes.
TEST(CceGap, OfOneProfileIsItsNashConv) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed)
    for (BestResponseClass c : {BestResponseClass::HistoryTree, BestResponseClass::MarkovMdp}) {
      SCOPED_TRACE(seed);
      const Scenario s = testing::tiny_scenario(seed, {3, 3, 2, 0, 2, 2, 3, true, false});
      const StorageGame game(s);
      const Policy p = testing::random_policy(game, seed);
      const CceGapResult r = cce_gap(game, {p}, with(c));
      const NashConvResult nc = nash_conv(game, p, with(c));
      EXPECT_EQ(r.method_name(), nc.method_name());
      EXPECT_NEAR(r.sum_over_users, nc.sum_over_users, 1e-12);
      EXPECT_NEAR(r.mean_per_user, nc.mean_per_user, 1e-12);
      double largest = -1e300;
      for (std::size_t i = 0; i < game.classes(); ++i) {
        EXPECT_NEAR(r.values[i], nc.values[i], 1e-12);
        largest = std::max(largest, nc.best_response_values[i] - nc.values[i]);
      }
      EXPECT_NEAR(r.max_per_user, largest, 1e-12);
    }
}

// gap_i(mixture) = max_σ E_k[V_i(σ, π_−i^k)] − E_k[V_i(π^k)] ≤ E_k[max_σ V_i(σ, π_−i^k) − V_i(π^k)]:
// a mixture's CCE gap is at most the mean of its profiles' NashConv, per user and in sum (equal
// when one σ is best against every profile). Strictly below it when the profiles' best responses
// differ: everyone at the lowest demand mixed with everyone at the highest.
TEST(CceGap, OfAMixtureIsAtMostTheMeanOfItsProfilesNashConv) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed)
    for (BestResponseClass c : {BestResponseClass::HistoryTree, BestResponseClass::MarkovMdp}) {
      SCOPED_TRACE(seed);
      const Scenario s = testing::tiny_scenario(seed, {3, 3, 2, 0, 2, 2, 3, true, false});
      const StorageGame game(s);
      const std::vector<Policy> profiles = random_profiles(game, seed, 2 + seed % 3);
      const CceGapResult r = cce_gap(game, profiles, with(c));
      std::vector<double> mean_gain(game.classes(), 0.0);
      double mean_sum = 0;
      for (const Policy& p : profiles) {
        const NashConvResult nc = nash_conv(game, p, with(c));
        mean_sum += nc.sum_over_users / static_cast<double>(profiles.size());
        for (std::size_t i = 0; i < game.classes(); ++i)
          mean_gain[i] += (nc.best_response_values[i] - nc.values[i]) / static_cast<double>(profiles.size());
      }
      for (std::size_t i = 0; i < game.classes(); ++i)
        EXPECT_LE(r.deviation_values[i] - r.values[i], mean_gain[i] + 1e-12) << i;
      EXPECT_LE(r.sum_over_users, mean_sum + 1e-12);
    }
  // Everyone at the lowest demand, or everyone at the highest: the best responses differ.
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE(seed);
    const StorageGame game(testing::tiny_scenario(seed, {3, 2, 2, 0, 4, 0, 4, false, false}));
    PurePolicy low, high;
    low.action.assign(game.states(), 0);
    high.action.resize(game.states());
    for (std::size_t i = 0; i < game.classes(); ++i)
      for (int t = 0; t < game.stages(); ++t)
        for (int l = 0; l < game.levels(); ++l)
          high.action[game.state_index(i, t, l, 0)] = game.action_count(i, t, l, 0) - 1;
    const std::vector<Policy> mixed{Policy::from_pure(game, low), Policy::from_pure(game, high)};
    const double mean = (nash_conv(game, mixed[0]).sum_over_users + nash_conv(game, mixed[1]).sum_over_users) / 2;
    // At seed 2 one σ happens to be best against both (equality); else strictly below.
    if (seed == 2)
      EXPECT_NEAR(cce_gap(game, mixed).sum_over_users, mean, 1e-9);
    else
      EXPECT_LT(cce_gap(game, mixed).sum_over_users, mean - 1e-3);
  }
}

// Without storage a profile's demands depend on (t, e) only, so the Markov MDP is exact for
// every profile of the mixture and gives the history tree's CCE gap.
TEST(CceGap, MarkovEqualsTheTreeWhenDemandsDependOnTheStageOnly) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    const Scenario s = testing::tiny_scenario(seed, {3, 3, 3, 0, 3, 0, 3, true, false});
    const StorageGame game(s);
    const std::vector<Policy> profiles = random_profiles(game, seed, 3);
    const CceGapResult tree = cce_gap(game, profiles, with(BestResponseClass::HistoryTree));
    const CceGapResult markov = cce_gap(game, profiles, with(BestResponseClass::MarkovMdp));
    EXPECT_TRUE(markov.certificate);
    EXPECT_EQ(markov.method_name(), "markov MDP (exact)");
    EXPECT_NEAR(markov.sum_over_users, tree.sum_over_users, 1e-10);
    EXPECT_NEAR(markov.max_per_user, tree.max_per_user, 1e-10);
  }
  // With storage and storage-dependent random profiles the Markov class says it is approximate.
  const Scenario s = testing::tiny_scenario(1, {3, 3, 2, 0, 2, 2, 3, true, false});
  const StorageGame game(s);
  EXPECT_FALSE(cce_gap(game, random_profiles(game, 1, 2), with(BestResponseClass::MarkovMdp)).certificate);
}

// Example 5's pure equilibrium (docs/model.md 6: store at stage 1 with d = 3, c = 2, release with
// d = 1, c = 2 at every level of stage 2), written down by hand: every mixture of copies of it has
// CCE gap 0; mixing in the uniform profile does not.
TEST(CceGap, IsZeroAtExample5sPureEquilibrium) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example5_2_users.toml"));
  const StorageGame game(s);
  PurePolicy pure;
  pure.action.assign(game.states(), 0);
  // The same demand at the unreachable states too (stage 1 at b = 1, stage 2 at b = 0), so that
  // the demands depend on (t, e) only.
  for (int l = 0; l < 3; ++l) {
    pure.action[game.state_index(0, 0, l, 0)] = find_action(game, 0, 0, l, 0, 3, 2);
    pure.action[game.state_index(0, 0, l, 1)] = find_action(game, 0, 0, l, 1, 3, 3);
    pure.action[game.state_index(0, 1, l, 1)] = find_action(game, 0, 1, l, 1, 1, 2);
    pure.action[game.state_index(0, 1, l, 0)] = find_action(game, 0, 1, l, 0, 1, 1);
  }
  for (std::int32_t a : pure.action) ASSERT_GE(a, 0);
  const Policy pme = Policy::from_pure(game, pure);
  for (BestResponseClass c : {BestResponseClass::HistoryTree, BestResponseClass::MarkovMdp}) {
    const CceGapResult one = cce_gap(game, {pme}, with(c)), three = cce_gap(game, {pme, pme, pme}, with(c));
    EXPECT_NEAR(one.mean_per_user, 0, 1e-12);
    EXPECT_NEAR(three.mean_per_user, 0, 1e-12);
    EXPECT_NEAR(three.max_per_user, 0, 1e-12);
    EXPECT_TRUE(three.certificate);  // pure at (t, e): its demands depend on the stage only
    // Its value by hand: H(2) − (a¹·6 + b¹)·3 at stage 1, then Σ_l p_l·(H(2) − (a²_l·2 + b²_l)·1).
    const double e2[] = {3, 2, 1}, p2[] = {0.3, 0.4, 0.3};
    double v = 1.8 - (6.0 / 21 + 1.5 / 11) * 3;
    for (int l = 0; l < 3; ++l) v += p2[l] * (1.8 - (2 / (2 * e2[l] + 1) + 1.5 / (e2[l] + 1)));
    EXPECT_NEAR(three.values[0], v, 1e-12);
    EXPECT_GT(cce_gap(game, {pme, Policy::uniform(game)}, with(c)).mean_per_user, 1e-3);
  }
}

// A weight is a number of copies: weights (1, 2, 3) give the uniform mixture of π¹, π², π², π³, π³, π³.
TEST(CceGap, WeightsCountCopies) {
  for (BestResponseClass c : {BestResponseClass::HistoryTree, BestResponseClass::MarkovMdp}) {
    const StorageGame game(testing::tiny_scenario(5, {3, 3, 2, 0, 2, 2, 3, true, false}));
    const std::vector<Policy> p = random_profiles(game, 5, 3);
    const CceGapResult weighted = cce_gap(game, p, {1, 2, 3}, with(c));
    const CceGapResult copies = cce_gap(game, {p[0], p[1], p[1], p[2], p[2], p[2]}, with(c));
    EXPECT_NEAR(weighted.sum_over_users, copies.sum_over_users, 1e-10);
    EXPECT_NEAR(weighted.max_per_user, copies.max_per_user, 1e-10);
    EXPECT_GT(std::abs(weighted.sum_over_users - cce_gap(game, p, with(c)).sum_over_users), 1e-6);
  }
}

TEST(CceGap, EmptyMixtureIsAnInternalError) {
  const StorageGame game(testing::tiny_scenario(1, {2, 2, 2, 0, 1, 1, 2, true, false}));
  EmpiricalPlay play(game);
  EXPECT_EQ(play.method(), BestResponseClass::HistoryTree);
  EXPECT_THROW((void)play.cce_gap(), std::exception);
  play.add(Policy::uniform(game));
  EXPECT_EQ(play.size(), 1);
  EXPECT_NO_THROW((void)play.cce_gap());
}

}  // namespace
}  // namespace smg
