#include "smg/storage_game/tracked_users.hpp"

#include <gtest/gtest.h>

#include "smg/inputs/scenario_file.hpp"

namespace smg {
namespace {

// Users 1, 2 and 5: no storage; users 3, 4: a battery of 1 unit; user 5 has a larger dmax.
// Every user has a θ of its own, so every user is a class of the storage game (class i =
// user i + 1); storage classes group them by sets and storage.
const char* kTwoKinds = R"(
[renewables]
forecast = [4, 6]
levels = [1, -1]
transition = [[0.25, 0.75], [0.5, 0.5]]
initial = [0.25, 0.75]
[pricing]
alpha = 1
beta = 1
gamma1 = 1
gamma2 = 1
[[users]]
theta = [1, 1.2]
dmax = 2
[[users]]
theta = [0.9, 1.1]
dmax = 2
bmax = 1
cmax = 3
[[users]]
theta = 1.3
dmax = 3
)";

TEST(TrackedUsers, StorageClassesGroupUsersWithTheSameSetsAndStorage) {
  const Scenario s = parse_scenario(kTwoKinds, "two-kinds");
  const StorageGame game(s);
  ASSERT_EQ(game.classes(), 5u);
  EXPECT_EQ(storage_classes(game, s.users), (std::vector<std::size_t>{0, 0, 1, 1, 2}));
}

TEST(TrackedUsers, StorageClassesAreOverTheGamesClassesOfIdenticalUsers) {
  // Users 1–3 identical (one class), users 4, 5 identical with a battery (one class), user 6
  // like 1–3 with another θ: classes {1–3}, {4, 5}, {6}; storage classes {class 1, class 3}, {class 2}.
  const std::string text = std::string(kTwoKinds).substr(0, std::string(kTwoKinds).find("[[users]]")) + R"(
[[users]]
count = 3
theta = 1
dmax = 2
[[users]]
count = 2
theta = 1
dmax = 2
bmax = 1
cmax = 3
[[users]]
theta = 1.5
dmax = 2
)";
  const Scenario s = parse_scenario(text, "classes");
  const StorageGame game(s);
  ASSERT_EQ(game.classes(), 3u);
  EXPECT_EQ(storage_classes(game, s.users), (std::vector<std::size_t>{0, 1, 0}));
  EXPECT_EQ(tracked_states(game, {1}).size(), 2u * 2u);  // 2 stages × b = 0, 1
}

// Users 1–3 have a battery of 1 unit: 1 ideal, 2 with rooftop PV, 3 that cannot charge (x̄ = 0,
// b¹ = 0); user 4 has PV only, user 5 nothing. Same sets (D = 0..2, cmax 3) and linear utility.
const char* kBatteries = R"(
[renewables]
forecast = [4, 6]
levels = [1, -1]
transition = [[0.25, 0.75], [0.5, 0.5]]
initial = [0.25, 0.75]
[pricing]
alpha = 1
beta = 1
gamma1 = 1
gamma2 = 1
[[users]]
theta = 1
dmax = 2
cmax = 3
bmax = 1
[[users]]
theta = 1.1
dmax = 2
cmax = 3
bmax = 1
generation_share = 0.5
[[users]]
theta = 1.2
dmax = 2
cmax = 3
bmax = 1
charge_limit = 0
[[users]]
theta = 1.3
dmax = 2
cmax = 3
generation_share = 0.5
[[users]]
theta = 1.4
dmax = 2
cmax = 3
)";

TEST(TrackedUsers, StorageClassesSeparateBatteryPhysicsAndIgnoreUnusableStorage) {
  const Scenario s = parse_scenario(kBatteries, "batteries");
  const StorageGame game(s);
  ASSERT_EQ(game.classes(), 5u);
  // PV makes user 2's battery another storage class than user 1's; user 3's battery never
  // charges and user 4 has PV alone: with user 5, none of them can store.
  EXPECT_EQ(storage_classes(game, s.users), (std::vector<std::size_t>{0, 1, 2, 2, 2}));
}

TEST(TrackedUsers, TrackedStatesAreEveryStageAtItsLikeliestLevelAndEveryB) {
  const Scenario s = parse_scenario(kTwoKinds, "two-kinds");
  const StorageGame game(s);
  // Stage 1: level 2 (Pr 0.75); stage 2: Pr(level 1) = 0.25·0.25 + 0.75·0.5 = 0.4375, so level 2.
  const std::vector<TrackedState> states = tracked_states(game, {0, 2});
  ASSERT_EQ(states.size(), 2u + 4u);
  EXPECT_EQ(states[0].class_index, 0u);
  EXPECT_EQ(states[0].level, 1);
  EXPECT_EQ(states[1].t, 1);
  EXPECT_EQ(states[1].level, 1);
  for (std::size_t k = 2; k < 6; ++k) EXPECT_EQ(states[k].class_index, 2u);
  EXPECT_EQ(states[2].b, 0);
  EXPECT_EQ(states[3].b, 1);
  EXPECT_EQ(states[4].t, 1);
}

TEST(TrackedUsers, CandidatesAreEveryClassWithinTheBudgetElseASpreadOfEveryStorageClass) {
  const Scenario s = parse_scenario(kTwoKinds, "two-kinds");
  const StorageGame game(s);
  EXPECT_EQ(candidate_classes(game, s.users, 10, 1'000'000), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  // A tiny budget: one class per storage class, the first of each.
  EXPECT_EQ(candidate_classes(game, s.users, 10, 1), (std::vector<std::size_t>{0, 2, 4}));
}

ActionTrace trace(std::size_t class_index, int t, int level, int b, std::vector<std::vector<double>> probabilities) {
  ActionTrace a;
  a.state = {class_index, t, level, b};
  a.actions.resize(probabilities.front().size());
  a.probabilities = std::move(probabilities);
  return a;
}

TEST(TrackedUsers, ChangeIsThePathLengthOfTheDistribution) {
  // ½(|0.5| + |0.5|) twice: the policy went to (1, 0) and back.
  EXPECT_DOUBLE_EQ(trace_change(trace(0, 0, 0, 0, {{0.5, 0.5}, {1, 0}, {0.5, 0.5}})), 1);
  EXPECT_DOUBLE_EQ(trace_change(trace(0, 0, 0, 0, {{0.2, 0.3, 0.5}})), 0);
  EXPECT_DOUBLE_EQ(trace_change(trace(0, 0, 0, 0, {{0.2, 0.3, 0.5}, {0.2, 0.5, 0.3}})), 0.2);
}

TEST(TrackedUsers, MostChangedClassesTakeEveryStorageClassFirst) {
  const Scenario s = parse_scenario(kTwoKinds, "two-kinds");
  const StorageGame game(s);
  StorageLearning r;
  r.policy = Policy::uniform(game);
  // Changes: user 1: 0.6, user 2: 0.9, user 4: 0.3 (its state b = 1 at t = 1 has weight 0:
  // b¹ = 0), user 5: 0.1. User 3 is not traced.
  const std::vector<std::vector<double>> moved06 = {{1, 0, 0}, {0.4, 0.6, 0}};
  r.traces = {trace(0, 0, 1, 0, moved06), trace(1, 0, 1, 0, {{1, 0, 0}, {0.1, 0.9, 0}}),
              trace(3, 0, 1, 0, {{1, 0}, {0.7, 0.3}}), trace(3, 0, 1, 1, {{1, 0}, {0.7, 0.3}}),
              trace(4, 0, 1, 0, {{1, 0, 0, 0}, {0.9, 0.1, 0, 0}})};
  const auto changes = policy_changes(game, r);
  ASSERT_EQ(changes.size(), 4u);
  EXPECT_EQ(changes[0].first, 0u);
  EXPECT_NEAR(changes[0].second, 0.6, 1e-12);
  EXPECT_NEAR(changes[1].second, 0.9, 1e-12);
  EXPECT_NEAR(changes[2].second, 0.3, 1e-12);
  EXPECT_NEAR(changes[3].second, 0.1, 1e-12);
  // Two places: the most changed of storage class 0 (user 2) and of storage class 1 (user 4),
  // not user 1.
  EXPECT_EQ(most_changed_classes(game, s.users, r, 2), (std::vector<std::size_t>{1, 3}));
  // Three: every storage class (users 2, 4, 5), although user 1 changed more than 4 and 5.
  EXPECT_EQ(most_changed_classes(game, s.users, r, 3), (std::vector<std::size_t>{1, 3, 4}));
  // Four: then the most changed of the rest.
  EXPECT_EQ(most_changed_classes(game, s.users, r, 4), (std::vector<std::size_t>{0, 1, 3, 4}));
  keep_traces(r, {1, 3});
  ASSERT_EQ(r.traces.size(), 3u);
  EXPECT_EQ(r.traces[0].state.class_index, 1u);
  EXPECT_EQ(r.traces[2].state.class_index, 3u);
}

TEST(TrackedUsers, MostChangedClassesTakeTheUsableBatteriesFirst) {
  const Scenario s = parse_scenario(kBatteries, "batteries");
  const StorageGame game(s);
  StorageLearning r;
  r.policy = Policy::uniform(game);
  // Changes: user 1: 0.2, user 2: 0.3, user 5 (no battery): 0.9.
  r.traces = {trace(0, 0, 1, 0, {{1, 0}, {0.8, 0.2}}), trace(1, 0, 1, 0, {{1, 0}, {0.7, 0.3}}),
              trace(4, 0, 1, 0, {{1, 0}, {0.1, 0.9}})};
  EXPECT_EQ(most_changed_classes(game, s.users, r, 1), (std::vector<std::size_t>{1}));
  EXPECT_EQ(most_changed_classes(game, s.users, r, 2), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(most_changed_classes(game, s.users, r, 3), (std::vector<std::size_t>{0, 1, 4}));
}

}  // namespace
}  // namespace smg
