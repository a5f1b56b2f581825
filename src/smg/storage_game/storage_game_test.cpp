#include "smg/storage_game/storage_game.hpp"

#include <gtest/gtest.h>

#include "smg/inputs/scenario_file.hpp"
#include "smg/util/error.hpp"
#include "storage_test_games.hpp"

#include <cmath>

namespace smg {
namespace {

TEST(StorageGame, FeasibleActionsAreExactlyTheConstraintsOfSpec24) {
  const testing::TinyGameSpec specs[] = {{2, 2, 2, 0, 4, 2, 6, false, false},
                                         {1, 2, 2, 1, 3, 1, 4, true, false},
                                         {1, 1, 1, 2, 3, 3, 2, true, false},
                                         {1, 1, 1, 0, 0, 0, 0, true, false}};
  for (const auto& spec : specs) {
    const Scenario s = testing::tiny_scenario(1, spec);
    const StorageGame game(s);
    for (int b = 0; b <= spec.bmax; ++b) {
      std::vector<StorageAction> expected;
      for (int d = spec.dmin; d <= spec.dmax; ++d)
        for (int c = 0; c <= spec.cmax; ++c)
          if (b + d - spec.bmax <= c && c <= b + d) expected.push_back({d, c});
      ASSERT_EQ(game.action_count(0, 1, 0, b), static_cast<int>(expected.size()));
      for (int k = 0; k < game.action_count(0, 1, 0, b); ++k) {
        EXPECT_EQ(game.action(0, 1, 0, b, k).demand, expected[static_cast<std::size_t>(k)].demand);
        EXPECT_EQ(game.action(0, 1, 0, b, k).consumption, expected[static_cast<std::size_t>(k)].consumption);
        const StorageTransition to = game.transition(0, 1, 0, b, k);
        EXPECT_EQ(to.low, b + game.action(0, 1, 0, b, k).demand - game.action(0, 1, 0, b, k).consumption);
        EXPECT_EQ(to.p_high, 0);
        EXPECT_EQ(game.action_cost(0, 1, 0, b, k), 0);
        EXPECT_EQ(find_action(game, 0, 1, 0, b, expected[static_cast<std::size_t>(k)].demand,
                              expected[static_cast<std::size_t>(k)].consumption),
                  k);
      }
    }
    for (int c = 0; c <= spec.cmax; ++c) EXPECT_EQ(game.utility(0, c), s.users.utility(0, c));
  }
}

// The counts of states and actions per user are computed before any table is built, in
// closed form: they must equal the enumeration for every small bound.
TEST(StorageGame, ActionCountsMatchEnumerationForEverySmallBound) {
  for (std::int32_t dmin = 0; dmin <= 2; ++dmin)
    for (std::int32_t dmax = dmin; dmax <= dmin + 3; ++dmax)
      for (std::int32_t bmax = 0; bmax <= 3; ++bmax)
        for (std::int32_t cmax = dmin; cmax <= dmax + bmax + 1; ++cmax) {
          const Scenario s = testing::tiny_scenario(5, {1, 2, 2, dmin, dmax, bmax, cmax, false, false});
          const StorageGame game(s);  // checks counted == built
          int total = 0;
          for (int b = 0; b <= bmax; ++b) {
            int expected = 0;
            for (int d = dmin; d <= dmax; ++d)
              for (int c = 0; c <= cmax; ++c) expected += b + d - bmax <= c && c <= b + d;
            EXPECT_EQ(game.action_count(0, 0, 0, b), expected) << dmin << " " << dmax << " " << bmax << " " << cmax;
            total += expected;
          }
          EXPECT_EQ(game.probabilities(), static_cast<std::size_t>(4 * total));
        }
}

// T·L·(bmax + 1) was computed in int (UBSan: signed overflow at T ≈ 1000, bmax = 720000).
TEST(StorageGame, StateAndActionCountsBeyondTheIndexRangeAreRefused) {
  std::string forecast;
  for (int t = 0; t < 1000; ++t) forecast += (t ? ", " : "") + std::string("10");
  const std::string head = "[renewables]\nforecast = [" + forecast +
                           "]\nlevels = [1, 0, -1]\ntransition = [[0.5, 0.25, 0.25], [0.25, 0.5, 0.25], "
                           "[0.25, 0.25, 0.5]]\n[pricing]\nalpha = 1\nbeta = 1\ngamma1 = 1\ngamma2 = 1\n";
  const Scenario big = parse_scenario(head + "[[users]]\ntheta = 1\ndmax = 0\ncmax = 0\nbmax = 720_000\n", "big");
  try {
    StorageGame game(big);
    FAIL() << "no error";
  } catch (const Error& e) {  // the source, the line and the key of the user's [[users]] group (line 10)
    EXPECT_EQ(std::string(e.what()),
              "big:10: users[0]: user 1 has 1000 stages × 3 renewable levels × 720001 storage levels = 2160003000 states, more "
              "than the limit of 2147483647 states per user; reduce bmax or the horizon");
  }
  const Scenario wide = parse_scenario(head + "[[users]]\ntheta = 1\ndmax = 2000\nbmax = 2000\n", "wide");
  try {
    StorageGame game(wide);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("users[0]: user 1 (dmin = 0, dmax = 2000, bmax = 2000, cmax = 4000) has more "
                                         "than 715827 feasible actions (d, c) per stage game"),
              std::string::npos)
        << e.what();
  }
}

TEST(StorageGame, UniformPolicyAndLayoutCoverEveryStateOnce) {
  const Scenario s = testing::tiny_scenario(2, {3, 3, 2, 0, 2, 2, 4, true, false});
  const StorageGame game(s);
  const Policy u = Policy::uniform(game);
  std::vector<int> hits(game.states(), 0);
  double total = 0;
  for (std::size_t i = 0; i < game.classes(); ++i)
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l)
        for (int b = 0; b < game.storage_levels(i); ++b) {
          ++hits[game.state_index(i, t, l, b)];
          for (int k = 0; k < game.action_count(i, t, l, b); ++k)
            total += u.probability[game.probability_index(i, t, l, b) + static_cast<std::size_t>(k)];
        }
  for (int h : hits) EXPECT_EQ(h, 1);
  EXPECT_NEAR(total, static_cast<double>(game.states()), 1e-9);
  EXPECT_EQ(u.probability.size(), game.probabilities());
}

TEST(StorageGame, LiftedPolicyConsumesWhatIsAvailable) {
  const Scenario s = testing::tiny_scenario(3, {2, 2, 2, 0, 2, 1, 3, false, false});
  const StorageGame game(s);
  std::vector<std::int32_t> demands;
  for (int k = 0; k < 2 * 2 * 2; ++k) demands.push_back(k % 3);
  const PurePolicy p = lifted_policy(game, s.users, DemandProfile::from_values(demands, 2 * 2, 2));
  for (std::size_t i = 0; i < 2; ++i)
    for (int t = 0; t < 2; ++t)
      for (int l = 0; l < 2; ++l)
        for (int b = 0; b < 2; ++b) {
          const StorageAction a = game.action(i, t, l, b, p.action[game.state_index(i, t, l, b)]);
          EXPECT_EQ(a.demand, demands[static_cast<std::size_t>(t * 2 + l) * 2 + i]);
          EXPECT_EQ(a.consumption, a.demand + b);
        }
}

// With battery physics and own generation the feasible actions, their lotteries and their
// costs at every state are those of the documented dynamics (tests' reference_step).
TEST(StorageGame, ActionsTransitionsAndCostsFollowTheBatteryDynamics) {
  std::size_t lotteries = 0, generation_tables = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    testing::TinyGameSpec spec{3, 3, 2, static_cast<std::int32_t>(seed % 2), 3, 3, 5, true, false};
    spec.random_battery = true;
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s, UserClasses::PerUser);
    for (std::size_t i = 0; i < game.classes(); ++i) {
      const StoragePhysics& p = s.users.storage_physics(i);
      EXPECT_EQ(game.ideal_storage(i), p.is_default());
      for (int t = 0; t < game.stages(); ++t)
        for (int l = 0; l < game.levels(); ++l) {
          const double g = testing::reference_generation(p, t, s.chain.energy(t, l));
          EXPECT_DOUBLE_EQ(game.own_generation(i, t, l), g);
          if (g > 0) ++generation_tables;
          for (int b = 0; b < game.storage_levels(i); ++b) {
            int k = 0;
            for (std::int32_t d = spec.dmin; d <= spec.dmax; ++d)
              for (std::int32_t c = 0; c <= spec.cmax; ++c) {
                const auto ref = testing::reference_step(p, b, spec.bmax, d, c, g);
                EXPECT_EQ(find_action(game, i, t, l, b, d, c) >= 0, ref.has_value()) << d << " " << c << " at b " << b;
                if (!ref) continue;
                ASSERT_LT(k, game.action_count(i, t, l, b));
                EXPECT_EQ(game.action(i, t, l, b, k).demand, d);  // ordered by d, then c
                EXPECT_EQ(game.action(i, t, l, b, k).consumption, c);
                const StorageTransition to = game.transition(i, t, l, b, k);
                EXPECT_NEAR(to.low + to.p_high, ref->next, 1e-9);  // E[b'] = β'
                EXPECT_EQ(to.low, static_cast<std::int32_t>(std::floor(ref->next + 1e-9)));
                EXPECT_NEAR(game.action_cost(i, t, l, b, k), ref->cost, 1e-12);
                if (to.p_high > 0) ++lotteries;
                ++k;
              }
            EXPECT_EQ(k, game.action_count(i, t, l, b));
            EXPECT_GE(find_action(game, i, t, l, b, spec.dmin, spec.dmin), 0);  // always feasible
          }
        }
    }
    // Layout: every state once, probabilities sum to one per state.
    const Policy u = Policy::uniform(game);
    std::vector<int> hits(game.probabilities(), 0);
    for (std::size_t i = 0; i < game.classes(); ++i)
      for (int t = 0; t < game.stages(); ++t)
        for (int l = 0; l < game.levels(); ++l)
          for (int b = 0; b < game.storage_levels(i); ++b)
            for (int k = 0; k < game.action_count(i, t, l, b); ++k)
              ++hits[game.probability_index(i, t, l, b) + static_cast<std::size_t>(k)];
    for (int h : hits) EXPECT_EQ(h, 1);
  }
  EXPECT_GT(lotteries, 100u);  // the tests above do see random transitions
  EXPECT_GT(generation_tables, 10u);
}

TEST(StorageGame, PhysicsSeparatesClasses) {
  testing::TinyGameSpec spec{1, 2, 2, 0, 2, 1, 3, false, false};
  Scenario s = testing::tiny_scenario(1, spec);
  UserGroup a;
  a.count = 3, a.theta = {1}, a.dmax = 2, a.bmax = 1, a.key = "users[0]";
  UserGroup b = a;
  b.physics.charge_efficiency = 0.9, b.key = "users[1]";
  s.users = Population::from_groups({a, b, a});
  s.validate();
  const StorageGame game(s);
  ASSERT_EQ(game.classes(), 2u);
  EXPECT_EQ(game.count(0), 6);
  EXPECT_EQ(game.count(1), 3);
  EXPECT_TRUE(game.ideal_storage(0));
  EXPECT_FALSE(game.ideal_storage(1));
}

TEST(StorageGame, TreeNodesCountOnlyReachablePaths) {
  Scenario s = testing::tiny_scenario(1, {1, 3, 3, 0, 1, 0, 1, false, false});
  s.chain = RenewableChain({5, 5, 5}, {-1, 0, 1}, {{{0.5, 0.5, 0}, {0, 1, 0}, {0.2, 0.3, 0.5}}}, {1, 0, 0});
  const StorageGame game(s);
  // paths: (0); (0,0), (0,1); (0,0,0), (0,0,1), (0,1,1)
  EXPECT_EQ(game.tree_nodes(100), 6u);
  EXPECT_EQ(game.tree_nodes(4), 4u);
}

std::string example3_with(const std::string& users) {
  return "[renewables]\nforecast = [10, 2]\nlevels = [1, 0, -1]\ninitial = [0, 1, 0]\n"
         "transition = [[0.3, 0.4, 0.3], [0.3, 0.4, 0.3], [0.3, 0.4, 0.3]]\n"
         "[pricing]\nalpha = 1\nbeta = 1.5\ngamma1 = 1\ngamma2 = 1\n[[users]]\n" +
         users;
}

std::string error_of(const std::string& text) {
  try {
    parse_scenario(text, "s.toml");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(UtilityTables, AreReadAndValidated) {
  const Scenario s = parse_scenario(
      example3_with("count = 2\nutility = [0, 0.9, 1.8, 1.8, 1.8]\ndmin = 1\ndmax = 3\nbmax = 1\ncmax = 4\n"), "s");
  ASSERT_EQ(s.users.size(), 2u);
  EXPECT_FALSE(s.users.linear_utility(1));
  EXPECT_EQ(s.users.utility(1, 3), 1.8);
  EXPECT_THROW(s.users.require_linear_utility("G2"), Error);
  EXPECT_NE(error_of(example3_with("utility = [0, 0.9, 1.8]\ndmin = 1\ndmax = 3\nbmax = 1\ncmax = 4\n"))
                .find("s.toml:12: users[0].utility: has 3 values, must have cmax + 1 = 5"),
            std::string::npos);
  EXPECT_NE(error_of(example3_with("utility = [0, 0.9, nan, 1.8, 1.8]\ndmin = 1\ndmax = 3\nbmax = 1\ncmax = 4\n"))
                .find("users[0].utility[2]"),
            std::string::npos);
  EXPECT_NE(error_of(example3_with("theta = 1\nutility = [0, 1, 2, 3, 4]\ndmax = 3\nbmax = 1\n")).find("exactly one"),
            std::string::npos);
  EXPECT_NE(error_of(example3_with("theta = 1\ndmin = 3\ndmax = 3\nbmax = 1\ncmax = 2\n"))
                .find("users[0].cmax: cmax = 2 < dmin = 3"),
            std::string::npos);
  EXPECT_NE(
      error_of(example3_with("theta = 1\ndmax = 3\nbmax = 1\ninitial_storage = 2\n")).find("users[0].initial_storage"),
      std::string::npos);
  EXPECT_NE(error_of(example3_with("dmax = 3\n")).find("users[0].theta: is missing"), std::string::npos);
}


// A window is the classes [first, last) with everything else of the game: class j is class
// first + j, and its layout is the slice of the whole game's.
TEST(StorageGame, AWindowIsItsClassesWithTheirSliceOfTheLayout) {
  const StorageGame game(testing::tiny_scenario(11, {12, 3, 2, 0, 2, 2, 3, false, false}));
  ASSERT_EQ(game.classes(), 12u);
  EXPECT_FALSE(game.is_window());
  const StorageGame w = game.window(4, 9);
  EXPECT_TRUE(w.is_window());
  ASSERT_EQ(w.classes(), 5u);
  EXPECT_EQ(w.class_offset(), 4u);
  EXPECT_EQ(w.whole_classes(), 12u);
  EXPECT_EQ(w.whole_users(), game.users());
  std::size_t users = 0;
  for (std::size_t j = 0; j < w.classes(); ++j) {
    const std::size_t i = 4 + j;
    users += static_cast<std::size_t>(game.count(i));
    EXPECT_EQ(w.count(j), game.count(i));
    EXPECT_EQ(w.stream_key(j), game.stream_key(i));
    EXPECT_EQ(w.first_user(j), game.first_user(i));
    EXPECT_EQ(w.theta(j), game.theta(i));
    EXPECT_EQ(w.class_probabilities(j), game.class_probabilities(i));
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l)
        for (int b = 0; b < game.storage_levels(i); ++b) {
          EXPECT_EQ(w.probability_index(j, t, l, b) + game.probability_index(4, 0, 0, 0),
                    game.probability_index(i, t, l, b));
          EXPECT_EQ(w.state_index(j, t, l, b) + game.state_index(4, 0, 0, 0), game.state_index(i, t, l, b));
          ASSERT_EQ(w.action_count(j, t, l, b), game.action_count(i, t, l, b));
          for (int k = 0; k < w.action_count(j, t, l, b); ++k)
            EXPECT_EQ(w.action(j, t, l, b, k).demand, game.action(i, t, l, b, k).demand);
        }
  }
  EXPECT_EQ(w.users(), users);
  EXPECT_EQ(w.probabilities(), game.probability_index(9, 0, 0, 0) - game.probability_index(4, 0, 0, 0));
  EXPECT_EQ(w.level_entries(), game.level_index(9, 0) - game.level_index(4, 0));
  const StorageGame inner = w.window(1, 3);  // a window of a window: classes 5 and 6
  EXPECT_EQ(inner.class_offset(), 5u);
  EXPECT_EQ(inner.whole_classes(), 12u);
  EXPECT_EQ(inner.count(0), game.count(5));
  // A window of every class is still a window (one process's part when the others hold none:
  // its sums are collectives as theirs are).
  EXPECT_EQ(game.window(0, 12).is_window(), true);
  EXPECT_EQ(game.window(12, 12).classes(), 0u);
}

}  // namespace
}  // namespace smg
