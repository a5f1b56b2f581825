#include "smg/leader/cce_band.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "smg/model/leader_costs.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/no_regret.hpp"
#include "smg/util/error.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

// Every user's payoff and U at a joint action, written out again from docs/model.md 2.3–2.4.
struct Brute {
  const Scenario& s;
  const StorageGame& game;
  int t, l;
  std::vector<int> count;
  double payoff(const std::vector<int>& a, std::size_t u) const {
    double D = 0;
    for (std::size_t v = 0; v < a.size(); ++v) D += game.action(game.user_classes()[v], t, l, 0, a[v]).demand;
    const StorageAction own = game.action(game.user_classes()[u], t, l, 0, a[u]);
    return s.users.utility(u, own.consumption) - s.pricing.price(D, t, l, s.chain.energy(t, l), a.size()) * own.demand;
  }
  double leader(const std::vector<int>& a) const {
    double D = 0;
    for (std::size_t v = 0; v < a.size(); ++v) D += game.action(game.user_classes()[v], t, l, 0, a[v]).demand;
    const double e = s.chain.energy(t, l);
    return stage_leader_payoff(*s.leader, s.pricing.price(D, t, l, e, a.size()), D, e);
  }
  std::vector<int> joint(std::size_t j) const {  // user-major digits, as CceBand
    std::vector<int> a(count.size());
    for (std::size_t u = count.size(); u-- > 0;) a[u] = static_cast<int>(j % count[u]), j /= count[u];
    return a;
  }
  // The largest violation of a CCE constraint by μ (≤ 0 when μ is a CCE).
  double violation(const std::vector<double>& mu) const {
    double worst = -std::numeric_limits<double>::infinity();
    for (std::size_t u = 0; u < count.size(); ++u)
      for (int k = 0; k < count[u]; ++k) {
        double gain = 0;
        for (std::size_t j = 0; j < mu.size(); ++j) {
          std::vector<int> a = joint(j), b = a;
          b[u] = k;
          gain += mu[j] * (payoff(b, u) - payoff(a, u));
        }
        worst = std::max(worst, gain);
      }
    return worst;
  }
  double expected_leader(const std::vector<double>& mu) const {
    double x = 0;
    for (std::size_t j = 0; j < mu.size(); ++j) x += mu[j] * leader(joint(j));
    return x;
  }
};

// Two users with two or three actions: the band's two distributions are CCEs (checked from the
// payoffs) attaining its bounds, every pure Nash equilibrium's U is inside it, and no CCE on a
// grid of the simplex (step 1/24 on 2 × 2 games) lies outside it.
TEST(CceBand, BoundsEveryCceOfSmallStageGamesFoundByBruteForce) {
  std::size_t games = 0, wider = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(seed);
    const Scenario s = testing::tiny_scenario(seed, {2, 1, 1, 0, seed % 2 == 0 ? 2 : 1, 0, 2, false, false});
    const StorageGame game(s);
    const CceBand band = stage_cce_band(game, 0, 0);
    Brute brute{s, game, 0, 0, band.action_counts};
    const std::size_t joints = band.highest_distribution.size();
    ASSERT_EQ(joints, static_cast<std::size_t>(band.action_counts[0] * band.action_counts[1]));
    for (const std::vector<double>* mu : {&band.highest_distribution, &band.lowest_distribution}) {
      double sum = 0;
      for (double x : *mu) {
        EXPECT_GE(x, -1e-9);
        sum += x;
      }
      EXPECT_NEAR(sum, 1, 1e-9);
      EXPECT_LE(brute.violation(*mu), 1e-7);
    }
    EXPECT_NEAR(brute.expected_leader(band.highest_distribution), band.highest, 1e-7);
    EXPECT_NEAR(brute.expected_leader(band.lowest_distribution), band.lowest, 1e-7);
    EXPECT_LE(band.lowest, band.highest + 1e-9);
    std::size_t pure = 0;
    double pure_low = std::numeric_limits<double>::infinity(), pure_high = -pure_low;
    for (std::size_t j = 0; j < joints; ++j) {
      std::vector<double> mu(joints, 0.0);
      mu[j] = 1;
      if (brute.violation(mu) > 1e-12) continue;
      ++pure;
      pure_low = std::min(pure_low, brute.leader(brute.joint(j)));
      pure_high = std::max(pure_high, brute.leader(brute.joint(j)));
      EXPECT_GE(brute.leader(brute.joint(j)), band.lowest - 1e-9);
      EXPECT_LE(brute.leader(brute.joint(j)), band.highest + 1e-9);
    }
    EXPECT_GE(pure, 1u);  // an exact potential game has a pure equilibrium
    if (band.highest > pure_high + 1e-6 || band.lowest < pure_low - 1e-6) ++wider;
    if (joints == 4) {
      constexpr int kSteps = 24;
      for (int a = 0; a <= kSteps; ++a)
        for (int b = 0; a + b <= kSteps; ++b)
          for (int c = 0; a + b + c <= kSteps; ++c) {
            const std::vector<double> mu{a / double(kSteps), b / double(kSteps), c / double(kSteps),
                                         (kSteps - a - b - c) / double(kSteps)};
            if (brute.violation(mu) > 0) continue;
            const double U = brute.expected_leader(mu);
            EXPECT_GE(U, band.lowest - 1e-9);
            EXPECT_LE(U, band.highest + 1e-9);
          }
    }
    ++games;
  }
  EXPECT_EQ(games, 6u);
  // What these games show (not a law): their CCEs give U no wider than their pure equilibria's, as
  // in Cournot games with a concave potential, where the correlated equilibrium is unique.
  EXPECT_EQ(wider, 0u);
}

// θ far above any price: the largest demand strictly dominates for every user, so the only CCE
// is that profile and the band is one point, its U.
TEST(CceBand, IsOnePointWhenEveryUserHasAStrictlyDominantAction) {
  Scenario s = testing::tiny_scenario(3, {3, 1, 1, 0, 2, 0, 2, false, false});
  std::vector<UserGroup> groups;
  for (int u = 0; u < 3; ++u) {
    UserGroup g;
    g.key = "users[" + std::to_string(u) + "]";
    g.dmin = 0, g.dmax = 2, g.cmax = 2;
    g.theta = {100.0 + u};
    groups.push_back(g);
  }
  s.users = Population::from_groups(groups);
  s.validate();
  const StorageGame game(s);
  const CceBand band = stage_cce_band(game, 0, 0);
  Brute brute{s, game, 0, 0, band.action_counts};
  const std::vector<int> top(3, band.action_counts[0] - 1);
  EXPECT_EQ(game.action(0, 0, 0, 0, top[0]).demand, 2);
  EXPECT_NEAR(band.highest, brute.leader(top), 1e-7);
  EXPECT_NEAR(band.lowest, brute.leader(top), 1e-7);
}

TEST(CceBand, RefusesStorageAndLargeGames) {
  const StorageGame with_battery(testing::tiny_scenario(1, {2, 1, 1, 0, 1, 1, 2, false, false}));
  try {
    (void)stage_cce_band(with_battery, 0, 0);
    ADD_FAILURE() << "no error";
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "users");
  }
  const StorageGame big(testing::tiny_scenario(1, {6, 1, 1, 0, 4, 0, 4, false, false}));  // 5^6 joints
  EXPECT_THROW((void)stage_cce_band(big, 0, 0, 10'000), SettingsError);
  EXPECT_NO_THROW((void)stage_cce_band(big, 0, 0, 20'000));
}

// A game of several stage games (T = 2, two renewable levels, three users, each with three demands):
// the whole game's band is Σ Pr(t, e)·(stage band), each stage band computed here by
// stage_cce_band; its ends are attained by the stage LPs' distributions (their U written out again
// by Brute); every selection of one pure stage equilibrium per stage game (a pure Markov Nash
// equilibrium of the game without storage, e.g. the potential maximiser's) has its U inside.
TEST(GameCceBand, IsTheReachWeightedSumOfTheStageBandsAndHoldsEveryPureEquilibrium) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(seed);
    const Scenario s = testing::tiny_scenario(seed, {3, 2, 2, 0, 2, 0, 2, false, false});
    const StorageGame game(s);
    const GameCceBand band = game_cce_band(game);
    const std::vector<double> reach = s.chain.reach_probabilities();
    double lowest = 0, highest = 0, attained_low = 0, attained_high = 0, pure_low = 0, pure_high = 0;
    std::size_t stages = 0;
    for (int t = 0; t < 2; ++t)
      for (int l = 0; l < 2; ++l) {
        const double p = reach[static_cast<std::size_t>(t * 2 + l)];
        if (p <= 0) continue;
        ++stages;
        const CceBand stage = stage_cce_band(game, t, l);
        lowest += p * stage.lowest, highest += p * stage.highest;
        Brute brute{s, game, t, l, stage.action_counts};
        attained_low += p * brute.expected_leader(stage.lowest_distribution);
        attained_high += p * brute.expected_leader(stage.highest_distribution);
        double low = std::numeric_limits<double>::infinity(), high = -low;
        for (std::size_t j = 0; j < stage.lowest_distribution.size(); ++j) {
          std::vector<double> mu(stage.lowest_distribution.size(), 0.0);
          mu[j] = 1;
          if (brute.violation(mu) > 1e-12) continue;
          low = std::min(low, brute.leader(brute.joint(j)));
          high = std::max(high, brute.leader(brute.joint(j)));
        }
        ASSERT_LT(low, std::numeric_limits<double>::infinity()) << "no pure equilibrium at " << t << ", " << l;
        pure_low += p * low, pure_high += p * high;
      }
    ASSERT_EQ(band.stages.size(), stages);
    EXPECT_EQ(band.largest_joint_actions, 27u);
    EXPECT_NEAR(band.lowest, lowest, 1e-9);
    EXPECT_NEAR(band.highest, highest, 1e-9);
    EXPECT_NEAR(attained_low, band.lowest, 1e-7);
    EXPECT_NEAR(attained_high, band.highest, 1e-7);
    EXPECT_TRUE(band.contains(pure_low, 1e-9)) << pure_low << " vs [" << band.lowest << ", " << band.highest << "]";
    EXPECT_TRUE(band.contains(pure_high, 1e-9)) << pure_high;
    ASSERT_TRUE(band.pure_nash);  // best-response dynamics stops: the stage games are potential games
    EXPECT_TRUE(band.contains(*band.pure_nash, 1e-9)) << *band.pure_nash;
    EXPECT_GE(*band.pure_nash, pure_low - 1e-9);
    EXPECT_LE(*band.pure_nash, pure_high + 1e-9);
  }
}

// Two users with two demands each, one stage and two renewable levels: every product profile of
// mixed stage strategies on a grid (step 1/40 per user and stage game) that is a Nash equilibrium
// of its stage game (no pure deviation gains more than 1e-12) has its game U inside the band; so
// does the learned play of regret matching, whose U is the exact evaluation of its average policy,
// checked within 1e-3·max(1, |U|) once its CCE gap per user is below 1e-3 (the tolerance is what
// this test asserts, not a bound proven from the gap).
TEST(GameCceBand, HoldsTheProductEquilibriaOfAGridAndTheLearnedPlay) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE(seed);
    const Scenario s = testing::tiny_scenario(seed, {2, 1, 2, 0, 1, 0, 1, false, false});
    const StorageGame game(s);
    const GameCceBand band = game_cce_band(game);
    const std::vector<double> reach = s.chain.reach_probabilities();
    std::vector<std::vector<double>> equilibria(2);  // per level: U of each product equilibrium found
    for (int l = 0; l < 2; ++l) {
      Brute brute{s, game, 0, l, {game.action_count(0, 0, l, 0), game.action_count(1, 0, l, 0)}};
      ASSERT_EQ(brute.count, (std::vector<int>{2, 2}));
      constexpr int kSteps = 40;
      for (int a = 0; a <= kSteps; ++a)
        for (int b = 0; b <= kSteps; ++b) {
          const double x = a / double(kSteps), y = b / double(kSteps);
          const std::vector<double> mu{(1 - x) * (1 - y), (1 - x) * y, x * (1 - y), x * y};
          if (brute.violation(mu) > 1e-12) continue;
          equilibria[static_cast<std::size_t>(l)].push_back(brute.expected_leader(mu));
        }
      ASSERT_FALSE(equilibria[static_cast<std::size_t>(l)].empty());
    }
    for (double u0 : equilibria[0])
      for (double u1 : equilibria[1]) {
        const double U = reach[0] * u0 + reach[1] * u1;
        EXPECT_TRUE(band.contains(U, 1e-9)) << U << " vs [" << band.lowest << ", " << band.highest << "]";
      }
    NoRegretOptions o;
    o.iterations = 4000;
    o.checkpoint_every = 0;
    const StorageLearning learned = no_regret_learning(game, o);
    ASSERT_FALSE(learned.cce_gap.empty());
    EXPECT_LE(learned.cce_gap.back().mean_per_user, 1e-3);
    const ProfileEvaluation e = evaluate_profile(game, learned.policy);
    ASSERT_TRUE(e.leader_payoff);
    EXPECT_TRUE(band.contains(*e.leader_payoff, 1e-3 * std::max(1.0, std::abs(*e.leader_payoff))))
        << *e.leader_payoff << " vs [" << band.lowest << ", " << band.highest << "]";
  }
}

TEST(GameCceBand, CountsTheJointActionsOfTheLargestStageGame) {
  const StorageGame big(testing::tiny_scenario(1, {6, 2, 2, 0, 4, 0, 4, false, false}));  // 5^6 joints
  EXPECT_EQ(largest_stage_joint_actions(big), 15625.0);
  EXPECT_THROW((void)game_cce_band(big, 10'000), SettingsError);
}

}  // namespace
}  // namespace smg
