// The storage game on classes of identical users equals the per-user game (every user its
// own class, UserClasses::PerUser, which is the layout and arithmetic of the per-user code):
// policies, beliefs, values, leader payoff and NashConv at every FP iteration, both
// variants; and class-level evaluation equals a brute-force enumeration over users.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/storage_game/path_tree_evaluation.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

constexpr double kTolerance = 1e-12;

::testing::AssertionResult near(double a, double b) {
  if (std::abs(a - b) <= kTolerance * std::max({1.0, std::abs(a), std::abs(b)})) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << a << " vs " << b << " (difference " << a - b << ")";
}

using testing::group;
using testing::random_population;

// 12 users in 3 classes, one of them split over two groups that are not adjacent:
// A (θ = 0.9, B = {0..2}) × 2, B (a utility table) × 4, A × 1, C (θ = 1.2, starts at b = 1) × 5.
Scenario twelve_users_in_three_classes() {
  Scenario s = testing::tiny_scenario(5, {1, 3, 2, 0, 2, 2, 4, false, false});
  UserGroup a = group(2, 2, 2, 4, 0);
  a.theta = {0.9};
  UserGroup b = group(4, 2, 1, 3, 0);
  b.utility = {0, 1.1, 1.7, 2.0};
  UserGroup a2 = a;
  a2.count = 1;
  UserGroup c = group(5, 2, 2, 4, 1);
  c.theta = {1.2};
  std::vector<UserGroup> groups{a, b, a2, c};
  for (std::size_t k = 0; k < groups.size(); ++k) groups[k].key = "users[" + std::to_string(k) + "]";
  s.users = Population::from_groups(groups);
  s.validate();
  return s;
}


// Every user's strategy in the class game (its class's) equals its own in the per-user game.
void expect_same_policy(const StorageGame& classes, const StorageGame& users, const Policy& pc, const Policy& pu) {
  const std::vector<std::uint32_t> of = classes.user_classes();
  for (std::size_t u = 0; u < users.classes(); ++u) {
    const std::size_t c = of[u];
    ASSERT_EQ(classes.class_probabilities(c), users.class_probabilities(u));
    for (int t = 0; t < users.stages(); ++t)
      for (int l = 0; l < users.levels(); ++l)
        for (int b = 0; b < users.storage_levels(u); ++b)
          for (int k = 0; k < users.action_count(u, t, l, b); ++k)
            ASSERT_TRUE(near(pc.probability[classes.probability_index(c, t, l, b) + static_cast<std::size_t>(k)],
                             pu.probability[users.probability_index(u, t, l, b) + static_cast<std::size_t>(k)]))
                << "user " << u << " (class " << c << ") at t " << t << ", l " << l << ", b " << b << ", k " << k;
  }
}

void expect_same_evaluation(const StorageGame& classes, const StorageGame& users, const ProfileEvaluation& ec,
                            const ProfileEvaluation& eu) {
  const std::vector<std::uint32_t> of = classes.user_classes();
  ASSERT_EQ(ec.values.size(), classes.classes());
  ASSERT_EQ(eu.values.size(), users.users());
  for (std::size_t u = 0; u < users.users(); ++u) EXPECT_TRUE(near(ec.values[of[u]], eu.values[u])) << "user " << u;
  for (std::size_t u = 0; u < eu.value_standard_errors.size(); ++u)
    EXPECT_TRUE(near(ec.value_standard_errors[of[u]], eu.value_standard_errors[u])) << "user " << u;
  ASSERT_EQ(ec.leader_payoff.has_value(), eu.leader_payoff.has_value());
  if (ec.leader_payoff) {
    EXPECT_TRUE(near(*ec.leader_payoff, *eu.leader_payoff));
  }
  ASSERT_EQ(ec.stages.size(), eu.stages.size());
  for (std::size_t k = 0; k < ec.stages.size(); ++k) {
    EXPECT_TRUE(near(ec.stages[k].total_demand, eu.stages[k].total_demand)) << "stage game " << k;
    EXPECT_TRUE(near(ec.stages[k].price, eu.stages[k].price)) << "stage game " << k;
  }
}

void expect_same_nashconv(const NashConvResult& c, const NashConvResult& u) {
  EXPECT_TRUE(near(c.sum_over_users, u.sum_over_users));
  EXPECT_TRUE(near(c.mean_per_user, u.mean_per_user));
  EXPECT_EQ(c.method_name(), u.method_name());
}

// FP + MDP after k = 1..K iterations: the class run equals the per-user run.
void expect_same_learning(const Scenario& s, std::int64_t iterations) {
  const StorageGame classes(s), users(s, UserClasses::PerUser);
  const std::vector<std::uint32_t> of = classes.user_classes();
  const std::size_t S = static_cast<std::size_t>(s.chain.stage_games());
  for (FictitiousPlayVariant variant : {FictitiousPlayVariant::Sampled, FictitiousPlayVariant::Expected}) {
    SCOPED_TRACE(to_string(variant));
    FictitiousPlayOptions o;
    o.variant = variant;
    o.seed = 11;
    o.checkpoint_every = 1;
    o.iterations = iterations;
    // NashConv (history tree) at every iteration.
    const StorageLearning rc = fictitious_play(classes, o), ru = fictitious_play(users, o);
    ASSERT_EQ(rc.nashconv.size(), static_cast<std::size_t>(iterations) + 1);
    ASSERT_EQ(ru.nashconv.size(), rc.nashconv.size());
    for (std::size_t k = 0; k < rc.nashconv.size(); ++k) {
      EXPECT_TRUE(near(rc.nashconv[k].sum_over_users, ru.nashconv[k].sum_over_users)) << "iteration " << k;
      EXPECT_TRUE(near(rc.nashconv[k].mean_per_user, ru.nashconv[k].mean_per_user)) << "iteration " << k;
      EXPECT_TRUE(
          near(rc.nashconv[k].sum_over_users, rc.nashconv[k].mean_per_user * static_cast<double>(s.users.size())));
      EXPECT_EQ(rc.nashconv[k].method, ru.nashconv[k].method);
    }
    // Policies, beliefs and values after every iteration.
    o.nashconv = false;
    for (std::int64_t k = 1; k <= iterations; ++k) {
      SCOPED_TRACE("after iteration " + std::to_string(k));
      o.iterations = k;
      const StorageLearning c = fictitious_play(classes, o), u = fictitious_play(users, o);
      expect_same_policy(classes, users, c.policy, u.policy);
      ASSERT_EQ(c.beliefs.size(), classes.classes() * S);
      for (std::size_t j = 0; j < users.users(); ++j)
        for (std::size_t st = 0; st < S; ++st)
          ASSERT_TRUE(near(c.beliefs[of[j] * S + st], u.beliefs[j * S + st])) << "user " << j << ", stage game " << st;
      expect_same_evaluation(classes, users, evaluate_path_tree(classes, c.policy, false).evaluation,
                             evaluate_path_tree(users, u.policy, false).evaluation);
    }
  }
}

TEST(ClassEquivalence, TwelveUsersInThreeClassesFormThreeClassesInOrderOfFirstAppearance) {
  const Scenario s = twelve_users_in_three_classes();
  const StorageGame game(s);
  ASSERT_EQ(game.users(), 12u);
  ASSERT_EQ(game.classes(), 3u);
  EXPECT_EQ(game.count(0), 3);  // A: users 1, 2 and 7
  EXPECT_EQ(game.count(1), 4);  // B: users 3..6
  EXPECT_EQ(game.count(2), 5);  // C: users 8..12
  EXPECT_EQ(game.first_user(0), 0u);
  EXPECT_EQ(game.first_user(1), 2u);
  EXPECT_EQ(game.first_user(2), 7u);
  EXPECT_EQ(game.user_classes(), (std::vector<std::uint32_t>{0, 0, 1, 1, 1, 1, 0, 2, 2, 2, 2, 2}));
  EXPECT_FALSE(game.linear_utility(1));
  EXPECT_EQ(game.theta(2), 1.2);
  EXPECT_EQ(game.initial_storage(2), 1);
  const StorageGame per_user(s, UserClasses::PerUser);
  EXPECT_EQ(per_user.classes(), 12u);
  EXPECT_EQ(per_user.users(), 12u);
  for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(per_user.count(i), 1);
  // The layout is per class: a quarter of the per-user one here.
  EXPECT_LT(game.probabilities() * 3, per_user.probabilities());
}

TEST(ClassEquivalence, FictitiousPlayOnTwelveUsersInThreeClassesEqualsThePerUserRun) {
  expect_same_learning(twelve_users_in_three_classes(), 12);
}

TEST(ClassEquivalence, FictitiousPlayOnRandomPopulationsEqualsThePerUserRun) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario s = random_population(seed);
    expect_same_learning(s, 8);
  }
}

// With random transitions the members of a class split over levels: the expected variant
// (exact E[D_−i | e]) still equals the per-user run; the sampled one draws each member's
// lottery (binomially per level) and feeds the class the members' mean observation, so it is
// its own process, reproducible and learning.
TEST(ClassEquivalence, ExpectedFictitiousPlayWithBatteryPhysicsEqualsThePerUserRun) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const Scenario s = random_population(seed, true);
    const StorageGame classes(s), users(s, UserClasses::PerUser);
    const std::vector<std::uint32_t> of = classes.user_classes();
    FictitiousPlayOptions o;
    o.variant = FictitiousPlayVariant::Expected;
    o.checkpoint_every = 1;
    o.iterations = 8;
    const StorageLearning rc = fictitious_play(classes, o), ru = fictitious_play(users, o);
    for (std::size_t k = 0; k < rc.nashconv.size(); ++k)
      EXPECT_TRUE(near(rc.nashconv[k].sum_over_users, ru.nashconv[k].sum_over_users)) << "iteration " << k;
    expect_same_policy(classes, users, rc.policy, ru.policy);
    o.variant = FictitiousPlayVariant::Sampled;
    o.iterations = 200;
    o.checkpoint_every = 0;
    const StorageLearning a = fictitious_play(classes, o), b = fictitious_play(classes, o);
    EXPECT_EQ(a.policy.probability, b.policy.probability);
    EXPECT_LT(a.nashconv.back().mean_per_user, a.nashconv.front().mean_per_user);
  }
}

TEST(ClassEquivalence, EvaluationsAndNashConvOfRandomPoliciesEqualThePerUserGame) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    // Seeds 7..10: battery physics, so every member's storage lottery is its own.
    const Scenario s = seed == 1 ? twelve_users_in_three_classes() : random_population(seed, seed > 6);
    const StorageGame classes(s), users(s, UserClasses::PerUser);
    const std::vector<std::uint32_t> of = classes.user_classes();
    // A random class policy, copied to every member in the per-user game.
    const Policy pc = testing::random_policy(classes, seed + 20);
    const Policy pu = testing::per_user_copy(classes, users, pc);
    expect_same_evaluation(classes, users, evaluate_path_tree(classes, pc, false).evaluation,
                           evaluate_path_tree(users, pu, false).evaluation);
    expect_same_evaluation(classes, users, evaluate_monte_carlo(classes, pc, 300, seed),
                           evaluate_monte_carlo(users, pu, 300, seed));
    expect_same_evaluation(classes, users, evaluate_lattice(classes, pc), evaluate_lattice(users, pu));
    const LatticePass lc = lattice_pass(classes, pc), lu = lattice_pass(users, pu);
    for (std::size_t u = 0; u < users.users(); ++u) {
      EXPECT_TRUE(near(lc.value(classes, of[u]), lu.value(users, u)));
      for (int st = 0; st < lc.stage_games; ++st) EXPECT_TRUE(near(lc.others_mean(of[u], st), lu.others_mean(u, st)));
    }
    EXPECT_EQ(demands_depend_only_on_stage(classes, pc), demands_depend_only_on_stage(users, pu));
    for (BestResponseClass method : {BestResponseClass::HistoryTree, BestResponseClass::MarkovMdp}) {
      NashConvOptions o;
      o.best_response = method;
      const NashConvResult nc = nash_conv(classes, pc, o), nu = nash_conv(users, pu, o);
      expect_same_nashconv(nc, nu);
      for (std::size_t u = 0; u < users.users(); ++u) {
        EXPECT_TRUE(near(nc.values[of[u]], nu.values[u]));
        EXPECT_TRUE(near(nc.best_response_values[of[u]], nu.best_response_values[u]));
      }
    }
  }
}

// The class-level tree evaluation against an enumeration of every user's actions.
TEST(ClassEquivalence, TreeValuesOfClassesEqualBruteForceOverUsers) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Scenario s = testing::tiny_scenario(seed, {1, 2, 2, 0, 1, 1, 2, seed % 2 == 0, false});
    UserGroup a = group(2, 1, 1, 2, 0), b = group(2, 1, 1, 2, 1);
    a.theta = {0.8};
    b.utility = {0, 1.2, 1.5};
    a.key = "users[0]", b.key = "users[1]";
    s.users = Population::from_groups({a, b});
    s.validate();
    const StorageGame game(s);
    ASSERT_EQ(game.classes(), 2u);
    const Policy policy = testing::random_policy(game, seed + 3);
    const testing::BruteForceValues brute = testing::brute_force_values(s, game, policy);
    const ProfileEvaluation tree = evaluate_path_tree(game, policy, false).evaluation;
    const std::vector<std::uint32_t> of = game.user_classes();
    for (std::size_t u = 0; u < 4; ++u) EXPECT_NEAR(tree.values[of[u]], brute.values[u], 1e-9) << "user " << u;
    EXPECT_NEAR(*tree.leader_payoff, brute.leader, 1e-9);
  }
}

// Lifted G2 equilibria: members of one class may get different demands; the NashConv per
// (class, demands) equals the per-user one.
TEST(ClassEquivalence, LiftedNashConvOfClassesEqualsThePerUserOne) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    Scenario s = testing::tiny_scenario(seed, {1, 3, 2, 0, 3, 1, 4, false, false});
    UserGroup a = group(5, 3, 1, 4, 0), b = group(3, 3, 1, 4, 1);
    a.theta = {0.7 + 0.1 * static_cast<double>(seed)};
    b.theta = {1.1};
    a.key = "users[0]", b.key = "users[1]";
    s.users = Population::from_groups({a, b, a});
    s.validate();
    const StorageGame classes(s), users(s, UserClasses::PerUser);
    ASSERT_EQ(classes.classes(), 2u);
    const DemandGameSolution g2 = DemandGameSolver(s).solve(s.pricing, {});
    const NashConvResult c = lifted_policy_nashconv(classes, s.users, g2, true);
    const NashConvResult u = lifted_policy_nashconv(users, s.users, g2, true);
    expect_same_nashconv(c, u);
    ASSERT_EQ(c.values.size(), 13u);
    for (std::size_t j = 0; j < 13; ++j) {
      EXPECT_TRUE(near(c.values[j], u.values[j]));
      EXPECT_TRUE(near(c.best_response_values[j], u.best_response_values[j]));
    }
    EXPECT_TRUE(lifted_policy_nashconv(classes, s.users, g2).values.empty());
  }
}

TEST(ClassEquivalence, ReportedNashConvClampsRoundingToZero) {
  EXPECT_EQ(reported_nashconv(-3e-11, -3e-13).sum_over_users, 0.0);
  EXPECT_EQ(reported_nashconv(-3e-11, -3e-13).mean_per_user, 0.0);
  EXPECT_FALSE(std::signbit(reported_nashconv(-0.0, -0.0).mean_per_user));
  EXPECT_EQ(reported_nashconv(-5e-13, 2e-13).sum_over_users, 0.0);  // 0 < mean, sum rounding
  EXPECT_EQ(reported_nashconv(-5e-13, 2e-13).mean_per_user, 2e-13);
  EXPECT_EQ(reported_nashconv(3, 1).sum_over_users, 3);
  EXPECT_EQ(reported_nashconv(-3e-6, -1e-6).mean_per_user, -1e-6);  // not rounding: shown as it is
}

}  // namespace
}  // namespace smg
