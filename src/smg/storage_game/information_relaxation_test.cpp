#include "smg/storage_game/information_relaxation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "cli_runner.hpp"
#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/storage_game/cce_gap.hpp"
#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/path_tree_evaluation.hpp"
#include "smg/util/random.hpp"
#include "storage_test_games.hpp"
#include "threaded_processes.hpp"

namespace smg {
namespace {

/// The exact history-tree gain V_i(BR_i, π_−i) − V_i(π) of every class.
std::vector<double> tree_gains(const StorageGame& game, const Policy& policy, std::vector<double>* values = nullptr) {
  const PathTreeResult tree = evaluate_path_tree(game, policy, true);
  std::vector<double> gains;
  for (std::size_t i = 0; i < game.classes(); ++i)
    gains.push_back(tree.best_response_values[i] - tree.evaluation.values[i]);
  if (values) *values = tree.evaluation.values;
  return gains;
}

RelaxationBoundOptions with(RelaxationPaths paths, RelaxationPenalty penalty, std::int64_t samples = 1000) {
  RelaxationBoundOptions o;
  o.paths = paths;
  o.penalty = penalty;
  o.samples = samples;
  return o;
}

/// A random V̂ (any finite one keeps the bound valid).
ValueFunctions random_value_functions(const StorageGame& game, std::uint64_t seed) {
  Rng rng(seed);
  ValueFunctions v(game.classes());
  for (std::size_t i = 0; i < game.classes(); ++i) {
    v[i].resize(static_cast<std::size_t>(game.stages() * game.levels() * game.storage_levels(i)));
    for (double& x : v[i]) x = 10 * (rng.uniform01() - 0.5);
  }
  return v;
}

/// A random mixed policy whose demand distribution at (t, l) is the same at every storage level
/// (the consumption may depend on b): the Markov MDP is then the user's exact problem.
Policy stage_demand_policy(const StorageGame& game, std::uint64_t seed) {
  Rng rng(seed);
  Policy p;
  p.probability.assign(game.probabilities(), 0.0);
  for (std::size_t i = 0; i < game.classes(); ++i)
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l) {
        std::vector<double> pd;
        double sum = 0;
        for (std::int32_t d = game.dmin(i); d <= game.dmax(i); ++d) sum += pd.emplace_back(0.1 + rng.uniform01());
        for (int b = 0; b < game.storage_levels(i); ++b)
          for (std::int32_t d = game.dmin(i); d <= game.dmax(i); ++d) {
            std::vector<int> feasible;
            for (std::int32_t c = 0; c <= game.cmax(i); ++c)
              if (const int k = find_action(game, i, t, l, b, d, c); k >= 0) feasible.push_back(k);
            EXPECT_FALSE(feasible.empty()) << "d " << d << " at b " << b;
            const int k =
                feasible[static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(feasible.size()) - 1))];
            p.probability[game.probability_index(i, t, l, b) + static_cast<std::size_t>(k)] =
                pd[static_cast<std::size_t>(d - game.dmin(i))] / sum;
          }
      }
  return p;
}

// The relaxed deviator sees more than any history-dependent one: on every random small game
// (ideal and lossy storage, sparse chains, utility tables and θ), with either penalty and with a
// random V̂, the exact bound is at least the exact history-tree gain of every class, and its V_i
// is the tree's.
TEST(InformationRelaxation, ExactBoundIsAtLeastTheHistoryTreeGainOnRandomGames) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    testing::TinyGameSpec spec{3, 3, 3, 0, 2, 2, 4, seed % 2 == 0, seed % 3 == 0};
    spec.random_battery = seed % 4 >= 2;
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s);
    const Policy p = testing::random_policy(game, seed + 100);
    std::vector<double> values;
    const std::vector<double> exact = tree_gains(game, p, &values);
    for (RelaxationPenalty penalty : {RelaxationPenalty::Markov, RelaxationPenalty::None}) {
      const RelaxationBound r = information_relaxation_bound(game, p, with(RelaxationPaths::Enumerate, penalty));
      ASSERT_TRUE(r.exact);
      EXPECT_EQ(r.paths, renewable_paths(game, 1000));
      EXPECT_EQ(r.standard_error, 0);
      for (std::size_t i = 0; i < game.classes(); ++i) {
        EXPECT_GE(r.gains[i], exact[i] - 1e-9) << "seed " << seed << " class " << i << " penalty " << r.penalty;
        EXPECT_NEAR(r.values[i], values[i], 1e-9);
        EXPECT_NEAR(r.relaxed_values[i] - r.values[i], r.gains[i], 1e-9);
      }
    }
    const RelaxationBound given = information_relaxation_bound(
        game, p, with(RelaxationPaths::Enumerate, RelaxationPenalty::Markov), random_value_functions(game, seed));
    EXPECT_EQ(given.penalty, "given");
    for (std::size_t i = 0; i < game.classes(); ++i) EXPECT_GE(given.gains[i], exact[i] - 1e-9) << "seed " << seed;
  }
}

// Without a penalty the relaxed deviator profits from foresight: on games with storage and
// concave utility the bound is strictly above the exact gain (so the check above can fail).
TEST(InformationRelaxation, WithoutAPenaltyForesightIsWorthSomething) {
  double excess = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Scenario s = testing::tiny_scenario(seed, {2, 3, 3, 0, 2, 2, 4, true, false});
    const StorageGame game(s);
    const Policy p = testing::random_policy(game, seed + 7);
    const std::vector<double> exact = tree_gains(game, p);
    const RelaxationBound r =
        information_relaxation_bound(game, p, with(RelaxationPaths::Enumerate, RelaxationPenalty::None));
    for (std::size_t i = 0; i < game.classes(); ++i) excess += r.gains[i] - exact[i];
  }
  EXPECT_GT(excess, 1e-3);
}

// With V̂ the deviator's true value function the penalty makes the bound tight: when every
// class's demand depends on (t, e) only, the Markov MDP's value is the true one, and the
// penalised bound equals the exact gain of every class (path by path, so also when sampled,
// where the control variates make every path's gain the same: its standard error is 0).
TEST(InformationRelaxation, PenalisedBoundIsTheExactGainWhenDemandsDependOnlyOnTheStage) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    testing::TinyGameSpec spec{3, 3, 3, 0, 2, 2, 4, seed % 2 == 0, seed % 3 == 0};
    spec.random_battery = seed % 4 >= 2;
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s);
    const Policy p = stage_demand_policy(game, seed);
    ASSERT_TRUE(demands_depend_only_on_stage(game, p));
    const std::vector<double> exact = tree_gains(game, p);
    const RelaxationBound r =
        information_relaxation_bound(game, p, with(RelaxationPaths::Enumerate, RelaxationPenalty::Markov));
    const RelaxationBound sampled =
        information_relaxation_bound(game, p, with(RelaxationPaths::Sample, RelaxationPenalty::Markov, 200));
    for (std::size_t i = 0; i < game.classes(); ++i) {
      EXPECT_NEAR(r.gains[i], exact[i], 1e-9) << "seed " << seed << " class " << i;
      // Sampled, W^ω − V̂_1(e¹, b¹) and V^ω less its control variate are constant: no error at all.
      EXPECT_LE(sampled.gain_standard_errors[i], 1e-9) << "seed " << seed;
      EXPECT_NEAR(sampled.gains[i], exact[i], 1e-9) << "seed " << seed;
    }
    const RelaxationBound none =
        information_relaxation_bound(game, p, with(RelaxationPaths::Enumerate, RelaxationPenalty::None));
    EXPECT_GE(none.mean_per_user, r.mean_per_user - 1e-9);
  }
}

// The sampled bound estimates the exact one: within 4 standard errors for a fixed seed, and the
// same seed gives the same numbers.
TEST(InformationRelaxation, SampledMeanApproachesTheExactBound) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    testing::TinyGameSpec spec{3, 4, 3, 0, 2, 2, 4, seed % 2 == 0, false};
    spec.random_battery = seed >= 3;
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s);
    const Policy p = testing::random_policy(game, seed + 10);
    for (RelaxationPenalty penalty : {RelaxationPenalty::Markov, RelaxationPenalty::None}) {
      const RelaxationBound exact = information_relaxation_bound(game, p, with(RelaxationPaths::Enumerate, penalty));
      RelaxationBoundOptions o = with(RelaxationPaths::Sample, penalty, 3000);
      o.seed = seed;
      const RelaxationBound sampled = information_relaxation_bound(game, p, o);
      ASSERT_FALSE(sampled.exact);
      EXPECT_EQ(sampled.paths, 3000u);
      EXPECT_GT(sampled.standard_error, 0);
      EXPECT_NEAR(sampled.mean_per_user, exact.mean_per_user, 4 * sampled.standard_error) << "seed " << seed;
      for (std::size_t i = 0; i < game.classes(); ++i)
        EXPECT_NEAR(sampled.gains[i], exact.gains[i], 4 * sampled.gain_standard_errors[i] + 1e-12);
      const RelaxationBound again = information_relaxation_bound(game, p, o);
      EXPECT_EQ(again.mean_per_user, sampled.mean_per_user);
      EXPECT_EQ(again.standard_error, sampled.standard_error);
    }
  }
}

// Auto enumerates when the chain has at most `samples` paths (example 2: 27), else samples.
TEST(InformationRelaxation, AutoEnumeratesSmallChainsAndSamplesLargeOnes) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  const StorageGame game(s);
  const Policy u = Policy::uniform(game);
  const std::uint64_t paths = renewable_paths(game, 1'000'000);
  RelaxationBoundOptions o;
  o.samples = static_cast<std::int64_t>(paths);
  const RelaxationBound exact = information_relaxation_bound(game, u, o);
  EXPECT_TRUE(exact.exact);
  EXPECT_EQ(exact.paths, paths);
  EXPECT_NE(exact.method_name().find("exact"), std::string::npos);
  o.samples = static_cast<std::int64_t>(paths) - 1;
  const RelaxationBound sampled = information_relaxation_bound(game, u, o);
  EXPECT_FALSE(sampled.exact);
  EXPECT_NE(sampled.method_name().find("sampled"), std::string::npos);
  o.samples = 1;
  EXPECT_THROW(information_relaxation_bound(game, u, o), SettingsError);
}

// At an exact equilibrium (the lifted G2 equilibrium of example 2, demands depending on (t, e)
// only) the penalised bound certifies it: every class's bound is 0 within rounding, while the
// unpenalised one is not.
TEST(InformationRelaxation, PenalisedBoundIsZeroAtTheLiftedEquilibriumOfExample2) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  const StorageGame game(s);
  const DemandGameSolution g2 = DemandGameSolver(s).solve(s.pricing, {});
  const Policy lifted = Policy::from_pure(game, lifted_policy(game, s.users, g2.demands));
  const RelaxationBound r = information_relaxation_bound(game, lifted);
  EXPECT_TRUE(r.exact);
  EXPECT_LE(std::abs(r.mean_per_user), 1e-9);
  for (double g : r.gains) EXPECT_LE(std::abs(g), 1e-9);
  RelaxationBoundOptions none;
  none.penalty = RelaxationPenalty::None;
  EXPECT_GE(information_relaxation_bound(game, lifted, none).mean_per_user, -1e-12);
}

TEST(InformationRelaxation, CountsThePositiveProbabilityPaths) {
  const Scenario s = testing::tiny_scenario(5, {2, 4, 3, 0, 2, 1, 3, false, true});
  const StorageGame game(s);
  // Brute force: every sequence of levels with positive probability.
  std::uint64_t count = 0;
  const int L = game.levels(), T = game.stages();
  for (int code = 0; code < static_cast<int>(std::pow(L, T)); ++code) {
    int x = code, prev = -1;
    double p = 1;
    for (int t = 0; t < T; ++t, x /= L) {
      const int l = x % L;
      p *= t == 0 ? game.chain().initial()[static_cast<std::size_t>(l)] : game.chain().transition(t - 1, prev, l);
      prev = l;
    }
    count += p > 0;
  }
  EXPECT_EQ(renewable_paths(game, 1'000'000), count);
  EXPECT_EQ(renewable_paths(game, 3), std::min<std::uint64_t>(3, count));
}

// Each process bounding its window of the classes (shard layouts of 1, 2, 3 and 4 processes,
// empty parts among them) gives the whole game's bound bit for bit: on a dense chain of 243
// paths (enumerated in chunks of 64) and a sparse one, with lossy batteries, both penalties
// and a given V̂, every path enumerated and 150 sampled (blocks of 64, the last short).
TEST(InformationRelaxation, ProcessesBoundingTheirWindowsGiveTheWholeGamesBits) {
  for (const bool sparse : {false, true}) {
    testing::TinyGameSpec spec{23, 5, 3, 0, 2, 2, 3, false, sparse};
    spec.random_battery = sparse;
    const StorageGame game(testing::tiny_scenario(sparse ? 8 : 5, spec));
    ASSERT_EQ(game.classes(), 23u);
    if (!sparse) {
      ASSERT_EQ(renewable_paths(game, 1000), 243u);
    }
    // A policy whose demand depends on the storage level (the Markov V̂ is not the true one).
    Policy policy = Policy::uniform(game);
    Rng rng(sparse ? 3 : 9);
    for (double& p : policy.probability) p *= 0.5 + rng.uniform01();
    const ValueFunctions given = random_value_functions(game, 17);
    const std::vector<ClassShards> layouts{shard_classes(game, 1), shard_classes(game, 2), shard_classes(game, 3),
                                           ClassShards{{0, 0, 9, 9, 23}}, ClassShards{{0, 22, 23, 23}}};
    for (const RelaxationPaths paths : {RelaxationPaths::Enumerate, RelaxationPaths::Sample})
      for (const int penalty : {0, 1, 2}) {  // markov, none, given
        RelaxationBoundOptions o = with(paths, penalty == 1 ? RelaxationPenalty::None : RelaxationPenalty::Markov, 150);
        o.seed = 11;
        const RelaxationBound whole = penalty == 2 ? information_relaxation_bound(game, policy, o, given)
                                                   : information_relaxation_bound(game, policy, o);
        for (const ClassShards& shards : layouts) {
          const int R = shards.parts();
          std::vector<RelaxationBound> part(static_cast<std::size_t>(R));
          testing::run_as_processes(R, [&](int r) {
            const StorageGame w = game.window(shards.first(r), shards.last(r));
            const std::size_t from = shards.first(r) < game.classes() ? game.probability_index(shards.first(r), 0, 0, 0)
                                                                      : game.probabilities();
            Policy mine;
            mine.probability.assign(policy.probability.begin() + static_cast<std::ptrdiff_t>(from),
                                    policy.probability.begin() + static_cast<std::ptrdiff_t>(from + w.probabilities()));
            const ValueFunctions mine_given(given.begin() + static_cast<std::ptrdiff_t>(shards.first(r)),
                                            given.begin() + static_cast<std::ptrdiff_t>(shards.last(r)));
            RelaxationBound& b = part[static_cast<std::size_t>(r)];
            b = penalty == 2 ? information_relaxation_bound(w, mine, o, mine_given)
                             : information_relaxation_bound(w, mine, o);
            EXPECT_EQ(b.gains.size(), w.classes());
            share_class_bound(processes(), shards, b);
          });
          for (std::size_t r = 0; r < part.size(); ++r) {
            const RelaxationBound& b = part[r];
            const std::string where = ::testing::PrintToString(shards.bounds) + " process " + std::to_string(r) +
                                      (sparse ? ", sparse" : ", dense") + ", penalty " + std::to_string(penalty) +
                                      (paths == RelaxationPaths::Sample ? ", sampled" : ", enumerated");
            EXPECT_EQ(b.gains, whole.gains) << where;
            EXPECT_EQ(b.gain_standard_errors, whole.gain_standard_errors) << where;
            EXPECT_EQ(b.relaxed_values, whole.relaxed_values) << where;
            EXPECT_EQ(b.values, whole.values) << where;
            EXPECT_EQ(b.sum_over_users, whole.sum_over_users) << where;
            EXPECT_EQ(b.mean_per_user, whole.mean_per_user) << where;
            EXPECT_EQ(b.standard_error, whole.standard_error) << where;
            EXPECT_EQ(b.paths, whole.paths) << where;
            EXPECT_EQ(b.exact, whole.exact) << where;
            EXPECT_EQ(b.penalty, whole.penalty) << where;
          }
        }
        EXPECT_EQ(whole.exact, paths == RelaxationPaths::Enumerate);
        EXPECT_GT(whole.mean_per_user, 0);  // not a bound of zeros, which would match anywhere
      }
  }
}

// The CCE gap's bound (MixtureRelaxation): a deviator who sees the renewable path, against the
// mixture's mean of the others' demand along it, does no worse than any history-dependent
// deviation fixed before the draw: on random small games and random mixtures the exact bound is
// at least the exact history-tree CCE gain of every class, and its values are the mixture's.
TEST(MixtureRelaxation, ExactBoundIsAtLeastTheHistoryTreeCceGapOnRandomGames) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    testing::TinyGameSpec spec{3, 3, 3, 0, 2, 2, 4, seed % 2 == 0, seed % 3 == 0};
    spec.random_battery = seed % 4 >= 2;
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s);
    std::vector<Policy> profiles;
    std::vector<double> weights;
    MixtureRelaxation relaxation(game, with(RelaxationPaths::Enumerate, RelaxationPenalty::None));
    for (std::uint64_t k = 0; k < 1 + seed % 4; ++k) {
      profiles.push_back(testing::random_policy(game, 100 * seed + k));
      weights.push_back(1.0 + static_cast<double>(k));
      relaxation.add(profiles.back(), weights.back());
    }
    NashConvOptions tree;
    tree.best_response = BestResponseClass::HistoryTree;
    const CceGapResult exact = cce_gap(game, profiles, weights, tree);
    const RelaxationBound r = relaxation.bound();
    ASSERT_TRUE(r.exact);
    EXPECT_EQ(r.paths, renewable_paths(game, 1000));
    EXPECT_EQ(relaxation.size(), static_cast<std::int64_t>(profiles.size()));
    for (std::size_t i = 0; i < game.classes(); ++i) {
      EXPECT_GE(r.gains[i], exact.deviation_values[i] - exact.values[i] - 1e-9) << "seed " << seed << " class " << i;
      EXPECT_NEAR(r.values[i], exact.values[i], 1e-9);
    }
    EXPECT_GE(r.mean_per_user, exact.mean_per_user - 1e-9) << "seed " << seed;
  }
}

// One profile: the mixture's bound is the NashConv bound of that policy (penalty none).
TEST(MixtureRelaxation, OfOneProfileIsThePolicysBound) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const Scenario s = testing::tiny_scenario(seed, {3, 3, 3, 0, 2, 2, 4, true, false});
    const StorageGame game(s);
    const Policy p = testing::random_policy(game, seed + 5);
    const RelaxationBoundOptions o = with(RelaxationPaths::Enumerate, RelaxationPenalty::None);
    MixtureRelaxation relaxation(game, o);
    relaxation.add(p, 2.5);
    const RelaxationBound mixture = relaxation.bound(), single = information_relaxation_bound(game, p, o);
    for (std::size_t i = 0; i < game.classes(); ++i) EXPECT_NEAR(mixture.gains[i], single.gains[i], 1e-9);
    EXPECT_NEAR(mixture.mean_per_user, single.mean_per_user, 1e-9);
  }
}

// Where the deviator's information does not matter (one renewable level: a deterministic chain,
// one path), the bound is the exact CCE gap itself, class by class.
TEST(MixtureRelaxation, IsTheExactCceGapOnADeterministicChain) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Scenario s = testing::tiny_scenario(seed, {3, 3, 1, 0, 2, 2, 4, seed % 2 == 0, false});
    const StorageGame game(s);
    ASSERT_EQ(renewable_paths(game, 10), 1u);
    std::vector<Policy> profiles;
    MixtureRelaxation relaxation(game, with(RelaxationPaths::Enumerate, RelaxationPenalty::None));
    for (std::uint64_t k = 0; k < 3; ++k) {
      profiles.push_back(testing::random_policy(game, 10 * seed + k));
      relaxation.add(profiles.back());
    }
    NashConvOptions tree;
    tree.best_response = BestResponseClass::HistoryTree;
    const CceGapResult exact = cce_gap(game, profiles, tree);
    const RelaxationBound r = relaxation.bound();
    for (std::size_t i = 0; i < game.classes(); ++i)
      EXPECT_NEAR(r.gains[i], exact.deviation_values[i] - exact.values[i], 1e-9) << "seed " << seed << " class " << i;
    EXPECT_NEAR(r.mean_per_user, exact.mean_per_user, 1e-9);
  }
}

// Sampled paths: a statistical certificate (its standard error), the same numbers for the same
// seed, within a few standard errors of the exact bound; a Markov penalty is refused.
TEST(MixtureRelaxation, SampledIsStatisticalAndRepeatsItself) {
  const Scenario s = testing::tiny_scenario(7, {3, 4, 3, 0, 2, 2, 4, true, false});
  const StorageGame game(s);
  const Policy a = testing::random_policy(game, 1), b = testing::random_policy(game, 2);
  const auto bound = [&](const RelaxationBoundOptions& o) {
    MixtureRelaxation r(game, o);
    r.add(a), r.add(b, 3);
    return r.bound();
  };
  const RelaxationBound exact = bound(with(RelaxationPaths::Enumerate, RelaxationPenalty::None));
  RelaxationBoundOptions o = with(RelaxationPaths::Sample, RelaxationPenalty::None, 4000);
  o.seed = 11;
  const RelaxationBound sampled = bound(o), again = bound(o);
  EXPECT_FALSE(sampled.exact);
  EXPECT_EQ(sampled.paths, 4000u);
  EXPECT_GT(sampled.standard_error, 0);
  EXPECT_EQ(sampled.mean_per_user, again.mean_per_user);
  EXPECT_NEAR(sampled.mean_per_user, exact.mean_per_user, 4 * sampled.standard_error);
  try {
    MixtureRelaxation refused(game, with(RelaxationPaths::Enumerate, RelaxationPenalty::Markov));
    ADD_FAILURE() << "a Markov penalty was accepted";
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "bound_penalty");
  }
}

}  // namespace
}  // namespace smg
