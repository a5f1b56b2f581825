#include "smg/storage_game/fictitious_play.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "cli_runner.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/storage_game/class_shards.hpp"
#include "smg/util/error.hpp"
#include "storage_test_games.hpp"
#include "threaded_processes.hpp"

namespace smg {
namespace {

// 1000 iterations with log-spaced NashConv checkpoints; `exponent` for both step sizes.
FictitiousPlayOptions thousand_iterations(FictitiousPlayVariant variant, double exponent = 1) {
  FictitiousPlayOptions o;
  o.iterations = 1000;
  o.variant = variant;
  o.checkpoint_every = 0;
  o.policy_step_exponent = exponent;
  o.belief_step_exponent = exponent;
  return o;
}

double nashconv_at(const StorageLearning& r, std::int64_t k) {
  for (const NashConvPoint& p : r.nashconv)
    if (p.iteration == k) return p.mean_per_user;
  ADD_FAILURE() << "no checkpoint at iteration " << k;
  return 0;
}

TEST(FictitiousPlay, CheckpointSchedules) {
  EXPECT_EQ(fictitious_play_checkpoints(25, 0), (std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 20, 25}));
  EXPECT_EQ(fictitious_play_checkpoints(100, 0).back(), 100);
  EXPECT_EQ(fictitious_play_checkpoints(25, 10), (std::vector<std::int64_t>{0, 10, 20, 25}));
  EXPECT_EQ(fictitious_play_checkpoints(3, 1), (std::vector<std::int64_t>{0, 1, 2, 3}));
}

// k += every overflowed (UBSan) for schedules near the largest iteration count.
TEST(FictitiousPlay, CheckpointSchedulesDoNotOverflow) {
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  EXPECT_EQ(fictitious_play_checkpoints(kMax, kMax / 2), (std::vector<std::int64_t>{0, kMax / 2, kMax - 1, kMax}));
  EXPECT_EQ(fictitious_play_checkpoints(kMax, kMax), (std::vector<std::int64_t>{0, kMax}));
  const std::vector<std::int64_t> log = fictitious_play_checkpoints(kMax, 0);
  EXPECT_EQ(log.back(), kMax);
  EXPECT_EQ(log[log.size() - 2], 9'000'000'000'000'000'000);
}

TEST(FictitiousPlay, CheckpointsBeyondTheMemoryBudgetAreRefusedBeforeStarting) {
  const StorageGame game(load_scenario(testing::source_path("scenarios/example3_3_users.toml")));
  FictitiousPlayOptions o;
  o.iterations = std::int64_t{1} << 50;
  o.checkpoint_every = 1;
  try {
    fictitious_play(game, o);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("FP + MDP on 3 users"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("GB of memory, more than the"), std::string::npos) << e.what();
    // The checkpoints make it: the refusal names the settings that change them.
    EXPECT_EQ(e.key(), "iterations") << e.what();
    EXPECT_NE(std::string(e.what()).find("`checkpoint_every`"), std::string::npos) << e.what();
  }
}

TEST(FictitiousPlay, NashConvDecreasesTowardZeroOnExample2) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  const StorageGame game(s);
  for (FictitiousPlayVariant variant : {FictitiousPlayVariant::Sampled, FictitiousPlayVariant::Expected}) {
    const StorageLearning r = fictitious_play(game, thousand_iterations(variant));
    ASSERT_EQ(r.nashconv.size(), r.checkpoints.size());
    for (const NashConvPoint& p : r.nashconv) {
      EXPECT_TRUE(p.certificate);
      EXPECT_GE(p.mean_per_user, 0);
    }
    const double n0 = nashconv_at(r, 0), n1 = nashconv_at(r, 1), n10 = nashconv_at(r, 10), n100 = nashconv_at(r, 100),
                 n1000 = nashconv_at(r, 1000);
    EXPECT_GT(n0, n1);
    EXPECT_GT(n1, n10);
    EXPECT_GT(n10, n100);
    EXPECT_GT(n100, n1000);
    EXPECT_LT(n1000, 0.02) << to_string(variant);
    // The averaged policy stays a distribution at every state.
    for (std::size_t i = 0; i < game.classes(); ++i)
      for (int b = 0; b < game.storage_levels(i); ++b) {
        const double* pi = r.policy.probability.data() + game.probability_index(i, 1, 0, b);
        double sum = 0;
        for (int k = 0; k < game.action_count(i, 1, 0, b); ++k) sum += pi[k];
        EXPECT_NEAR(sum, 1, 1e-12);
      }
  }
}

TEST(FictitiousPlay, IsReproducibleAndTheSeedMatters) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  const StorageGame game(s);
  FictitiousPlayOptions o;
  o.iterations = 50;
  o.nashconv = false;
  const StorageLearning a = fictitious_play(game, o), b = fictitious_play(game, o);
  EXPECT_EQ(a.policy.probability, b.policy.probability);
  EXPECT_EQ(a.beliefs, b.beliefs);
  o.seed = 2;
  EXPECT_NE(fictitious_play(game, o).beliefs, a.beliefs);
  o.variant = FictitiousPlayVariant::Expected;
  const StorageLearning e1 = fictitious_play(game, o);
  o.seed = 3;  // the expected variant draws nothing
  EXPECT_EQ(fictitious_play(game, o).policy.probability, e1.policy.probability);
}

// A time limit stops at the first checkpoint reached after it, with that checkpoint's policy:
// with a limit already passed at iteration 10, the run is the first 10 iterations of the full one.
TEST(FictitiousPlay, ATimeLimitStopsAtTheNextCheckpoint) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  const StorageGame game(s);
  FictitiousPlayOptions o;
  o.iterations = 1000;
  o.checkpoint_every = 10;
  o.nashconv = false;
  o.time_limit = 1e-12;
  const StorageLearning limited = fictitious_play(game, o);
  EXPECT_EQ(limited.iterations, 10);
  EXPECT_TRUE(limited.time_limit_reached);
  EXPECT_FALSE(limited.converged);
  o.time_limit = 0;
  o.iterations = 10;
  const StorageLearning ten = fictitious_play(game, o);
  EXPECT_FALSE(ten.time_limit_reached);
  EXPECT_EQ(limited.policy.probability, ten.policy.probability);
  o.time_limit = -1;
  try {
    fictitious_play(game, o);
    FAIL() << "a negative time limit was accepted";
  } catch (const SettingsError& e) {
    EXPECT_EQ(e.key(), "time_limit");
  }
}

TEST(FictitiousPlay, RejectsBadOptions) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example3_3_users.toml"));
  const StorageGame game(s);
  FictitiousPlayOptions o;
  o.iterations = 0;
  EXPECT_THROW(fictitious_play(game, o), Error);
  o.iterations = 5;
  o.policy_step_exponent = 0.5;
  EXPECT_THROW(fictitious_play(game, o), Error);
  o.policy_step_exponent = 1;
  o.tracked = {{3, 0, 0, 0}};
  EXPECT_THROW(fictitious_play(game, o), Error);
  o.tracked.clear();
  o.step_offset = -1;
  EXPECT_THROW(fictitious_play(game, o), SettingsError);
}

// Example 5, checked independently of the library from docs/model.md 6: against every pure strategy
// of the opponent (on its reachable states), the storage strategy (t=1: d=3, c=2; t=2: d=1,
// c=2) pays strictly more than every non-storage strategy (c = d at both stages, d at stage
// 2 free per renewable level).
TEST(Example3, StorageStrictlyDominatesEveryNonStorageStrategy) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example5_2_users.toml"));
  const StorageGame game(s);
  const double H[] = {0, 0.9, 1.8, 1.8, 1.8};
  const double a1 = 1.0 / (2 * 10 + 1), b1 = 1.5 / (10 + 1);
  const double e2[] = {3, 2, 1}, p2[] = {0.3, 0.4, 0.3};  // levels (+1, 0, −1) of forecast 2
  double a2[3], b2[3];
  for (int l = 0; l < 3; ++l) a2[l] = 1.0 / (2 * e2[l] + 1), b2[l] = 1.5 / (e2[l] + 1);
  // The scenario file says the same.
  EXPECT_NEAR(game.slope(0, 1), a1, 1e-15);
  EXPECT_NEAR(game.intercept(0, 1), b1, 1e-15);
  EXPECT_EQ(game.chain().initial(), (std::vector<double>{0, 1, 0}));
  for (int l = 0; l < 3; ++l) {
    EXPECT_NEAR(game.slope(1, l), a2[l], 1e-15);
    EXPECT_NEAR(game.intercept(1, l), b2[l], 1e-15);
    EXPECT_NEAR(game.chain().transition(0, 1, l), p2[l], 1e-15);
  }
  for (int c = 0; c <= 4; ++c) EXPECT_EQ(game.utility(0, c), H[c]);

  // Own value given the opponent's demands D1 and D2[l].
  auto value = [&](int d1, int c1, const int d2[3], const int c2[3], int D1, const int D2[3]) {
    double v = H[c1] - (a1 * (d1 + D1) + b1) * d1;
    for (int l = 0; l < 3; ++l) v += p2[l] * (H[c2[l]] - (a2[l] * (d2[l] + D2[l]) + b2[l]) * d2[l]);
    return v;
  };
  // Opponent actions at b: (d, c) with d ∈ {1,2,3}, b + d − 1 ≤ c ≤ b + d.
  struct Act {
    int d, c;
  };
  std::vector<Act> at[2];
  for (int b = 0; b < 2; ++b)
    for (int d = 1; d <= 3; ++d)
      for (int c = std::max(0, b + d - 1); c <= std::min(4, b + d); ++c) at[b].push_back({d, c});
  ASSERT_EQ(at[0].size(), 6u);
  ASSERT_EQ(at[1].size(), 6u);
  std::size_t opponents = 0;
  double smallest_margin = 1e300;
  const int store_d2[3] = {1, 1, 1}, store_c2[3] = {2, 2, 2};
  for (const Act& first : at[0]) {
    const int ob = first.d - first.c;                           // opponent's storage at stage 2
    for (int code = 0; code < 6 * 6 * 6 * 6 * 6 * 6; ++code) {  // its action at every (level, b) of stage 2
      int D2[3], rest = code;
      for (int l = 0; l < 3; ++l) {
        int pick[2];
        for (int b = 0; b < 2; ++b) pick[b] = rest % 6, rest /= 6;
        D2[l] = at[ob][static_cast<std::size_t>(pick[ob])].d;
      }
      ++opponents;
      const double storage = value(3, 2, store_d2, store_c2, first.d, D2);
      for (int d1 = 1; d1 <= 3; ++d1)
        for (int k = 0; k < 27; ++k) {
          const int d2[3] = {1 + k % 3, 1 + k / 3 % 3, 1 + k / 9};
          smallest_margin = std::min(smallest_margin, storage - value(d1, d1, d2, d2, first.d, D2));
        }
    }
  }
  EXPECT_EQ(opponents, 6u * 46656u);
  EXPECT_GT(smallest_margin, 0.05);
}

TEST(Example3, LearnedPolicyStoresAtStage1) {
  const Scenario s = load_scenario(testing::source_path("scenarios/example5_2_users.toml"));
  const StorageGame game(s);
  ASSERT_EQ(game.classes(), 1u);  // two identical users
  EXPECT_EQ(game.count(0), 2);
  for (FictitiousPlayVariant variant : {FictitiousPlayVariant::Sampled, FictitiousPlayVariant::Expected}) {
    const StorageLearning r = fictitious_play(game, thousand_iterations(variant));
    for (std::size_t i = 0; i < game.classes(); ++i) {
      const int store = find_action(game, i, 0, 1, 0, 3, 2);
      ASSERT_GE(store, 0);
      EXPECT_GT(r.policy.probability[game.probability_index(i, 0, 1, 0) + static_cast<std::size_t>(store)], 0.99);
      for (int l = 0; l < 3; ++l) {
        const int release = find_action(game, i, 1, l, 1, 1, 2);
        EXPECT_GT(r.policy.probability[game.probability_index(i, 1, l, 1) + static_cast<std::size_t>(release)], 0.99);
      }
    }
    // NashConv falls like the weight 1/(k+1) left on the uniform start.
    EXPECT_LT(nashconv_at(r, 1000), 0.005);
    EXPECT_LT(nashconv_at(r, 1000), nashconv_at(r, 100) / 5);
  }
}

// Steps α_k = β_k = k^−0.6 also satisfy Σα = ∞, Σα² < ∞ (docs/model.md 4.6) and forget the uniform
// start much faster (its weight is Π(1 − α_j) ≈ exp(−k^0.4/0.4)): NashConv ≤ 1e-6 well
// within 1000 iterations on Example 5 (and on Example 3), by the exact history-tree class.
TEST(Example3, FasterStepsReachNashConvBelowOneMillionth) {
  for (const char* file : {"scenarios/example5_2_users.toml", "scenarios/example3_3_users.toml"}) {
    const Scenario s = load_scenario(testing::source_path(file));
    const StorageGame game(s);
    for (FictitiousPlayVariant variant : {FictitiousPlayVariant::Sampled, FictitiousPlayVariant::Expected}) {
      const StorageLearning r = fictitious_play(game, thousand_iterations(variant, 0.6));
      ASSERT_FALSE(r.nashconv.empty());
      EXPECT_EQ(r.nashconv.back().iteration, 1000);
      EXPECT_TRUE(r.nashconv.back().certificate) << r.nashconv.back().method;
      EXPECT_LE(r.nashconv.back().mean_per_user, 1e-6) << file << " " << to_string(variant);
    }
  }
}

}  // namespace
}  // namespace smg

namespace smg {
namespace {

// Example 5's households with a 90 % round-trip battery (η_c = η_d = √0.9), a standing loss,
// a throughput cost and rooftop PV for some: b' is a lottery, classes split over levels.
Scenario example5_with_batteries() {
  Scenario s = load_scenario(testing::source_path("scenarios/example5_2_users.toml"));
  UserGroup battery;
  battery.key = "users[0]", battery.count = 3, battery.utility = {0, 0.9, 1.8, 1.8, 1.8};
  battery.dmin = 1, battery.dmax = 3, battery.bmax = 1, battery.cmax = 4;
  battery.physics.charge_efficiency = battery.physics.discharge_efficiency = std::sqrt(0.9);
  battery.physics.standing_loss = 0.02;
  battery.physics.throughput_cost = 0.01;
  UserGroup pv = battery;
  pv.key = "users[1]", pv.count = 2;
  pv.physics.generation_share = 0.05;
  s.users = Population::from_groups({battery, pv});
  s.validate();
  return s;
}

TEST(FictitiousPlay, LearnsWithLossyBatteriesAndOwnGeneration) {
  const Scenario s = example5_with_batteries();
  const StorageGame game(s);
  ASSERT_EQ(game.classes(), 2u);
  for (FictitiousPlayVariant variant : {FictitiousPlayVariant::Sampled, FictitiousPlayVariant::Expected}) {
    SCOPED_TRACE(to_string(variant));
    const StorageLearning r = fictitious_play(game, thousand_iterations(variant, 0.6));
    for (const NashConvPoint& p : r.nashconv) {
      EXPECT_TRUE(p.certificate);
      EXPECT_GE(p.mean_per_user, 0);
    }
    // From 2.0 at the uniform start (measured: 0.0175 / 0.0143 at 10, 2.5e-4 / 2.9e-4 at 100,
    // 5.7e-4 / 2.4e-5 at 1000 for sampled / expected).
    EXPECT_GT(nashconv_at(r, 0), 1);
    EXPECT_LT(nashconv_at(r, 100), 0.01);
    EXPECT_LT(nashconv_at(r, 1000), 0.002);
    EXPECT_EQ(fictitious_play(game, thousand_iterations(variant, 0.6)).policy.probability, r.policy.probability);
  }
}

// A step offset k₀ continues a run: K₁ iterations, then K₂ more from its policy and beliefs
// with k₀ = K₁, equal K₁ + K₂ iterations in one run (the expected variant draws nothing), for
// both averages. Without the offset the continuation differs (its first step is 2^−ρ).
TEST(FictitiousPlay, AStepOffsetContinuesAnEarlierRun) {
  const StorageGame game(example5_with_batteries());
  for (FictitiousPlayAveraging averaging :
       {FictitiousPlayAveraging::PerState, FictitiousPlayAveraging::ReachWeighted}) {
    SCOPED_TRACE(to_string(averaging));
    FictitiousPlayOptions o;
    o.variant = FictitiousPlayVariant::Expected;
    o.averaging = averaging;
    o.policy_step_exponent = o.belief_step_exponent = 0.8;
    o.nashconv = false;
    o.iterations = 30;
    const StorageLearning whole = fictitious_play(game, o);
    o.iterations = 12;
    const StorageLearning first = fictitious_play(game, o);
    o.iterations = 18;
    o.initial_policy = first.policy;
    o.initial_beliefs = first.beliefs;
    const StorageLearning restarted = fictitious_play(game, o);
    o.step_offset = 12;
    const StorageLearning continued = fictitious_play(game, o);
    ASSERT_EQ(continued.policy.probability.size(), whole.policy.probability.size());
    double policy_gap = 0, restart_gap = 0, belief_gap = 0;
    for (std::size_t k = 0; k < whole.policy.probability.size(); ++k) {
      policy_gap = std::max(policy_gap, std::abs(continued.policy.probability[k] - whole.policy.probability[k]));
      restart_gap = std::max(restart_gap, std::abs(restarted.policy.probability[k] - whole.policy.probability[k]));
    }
    for (std::size_t k = 0; k < whole.beliefs.size(); ++k)
      belief_gap = std::max(belief_gap, std::abs(continued.beliefs[k] - whole.beliefs[k]));
    EXPECT_LT(policy_gap, 1e-12);
    EXPECT_LT(belief_gap, 1e-9);
    EXPECT_GT(restart_gap, 1e-3);
  }
}


// With `shard`, each of R processes allocates only its classes' policy and beliefs, and the
// processes' parts, put side by side in class order, are the one-process run's bits, as are the
// Markov NashConv and the traced probabilities at every checkpoint (R = 3 on 2 classes leaves a
// process with none).
TEST(FictitiousPlay, AShardedRunHoldsOnlyItsClassesAndKeepsTheBitsOfOneProcess) {
  for (const std::size_t users : {std::size_t{29}, std::size_t{2}}) {
    const StorageGame game(testing::tiny_scenario(7, {users, 3, 2, 0, 2, 2, 3, false, false}));
    ASSERT_EQ(game.classes(), users);
    for (const FictitiousPlayVariant variant : {FictitiousPlayVariant::Sampled, FictitiousPlayVariant::Expected})
      for (const FictitiousPlayAveraging averaging :
           {FictitiousPlayAveraging::PerState, FictitiousPlayAveraging::ReachWeighted}) {
        FictitiousPlayOptions o;
        o.iterations = 9;
        o.variant = variant;
        o.averaging = averaging;
        o.checkpoint_every = 3;
        o.nashconv_options.best_response = BestResponseClass::MarkovMdp;
        const StorageLearning serial = fictitious_play(game, o);
        o.shard = true;
        for (int R : {2, 3}) {
          const ClassShards shards = shard_classes(game, R);
          std::vector<StorageLearning> part(static_cast<std::size_t>(R));
          testing::run_as_processes(R, [&](int r) { part[static_cast<std::size_t>(r)] = fictitious_play(game, o); });
          std::vector<double> policy, beliefs;
          for (int r = 0; r < R; ++r) {
            const StorageLearning& p = part[static_cast<std::size_t>(r)];
            const StorageGame w = game.window(shards.first(r), shards.last(r));
            EXPECT_TRUE(p.sharded);
            EXPECT_EQ(p.first_class, shards.first(r));
            EXPECT_EQ(p.last_class, shards.last(r));
            EXPECT_EQ(p.policy.probability.size(), w.probabilities()) << "process " << r << " of " << R;
            EXPECT_EQ(p.beliefs.size(), w.classes() * static_cast<std::size_t>(game.stages() * game.levels()));
            policy.insert(policy.end(), p.policy.probability.begin(), p.policy.probability.end());
            beliefs.insert(beliefs.end(), p.beliefs.begin(), p.beliefs.end());
            ASSERT_EQ(p.nashconv.size(), serial.nashconv.size());
            for (std::size_t c = 0; c < serial.nashconv.size(); ++c)
              EXPECT_EQ(p.nashconv[c].sum_over_users, serial.nashconv[c].sum_over_users);
            ASSERT_EQ(p.traces.size(), serial.traces.size());
            for (std::size_t j = 0; j < serial.traces.size(); ++j)
              EXPECT_EQ(p.traces[j].probabilities, serial.traces[j].probabilities);
          }
          EXPECT_EQ(policy, serial.policy.probability) << R << " processes, " << to_string(variant);
          EXPECT_EQ(beliefs, serial.beliefs);
        }
      }
  }
}

}  // namespace
}  // namespace smg
