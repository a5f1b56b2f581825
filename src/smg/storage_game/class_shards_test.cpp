#include "smg/storage_game/class_shards.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "storage_test_games.hpp"
#include "threaded_processes.hpp"

namespace smg {
namespace {

std::size_t class_probabilities(const StorageGame& game, std::size_t i) {
  const std::size_t end = i + 1 < game.classes() ? game.probability_index(i + 1, 0, 0, 0) : game.probabilities();
  return end - game.probability_index(i, 0, 0, 0);
}

// The parts tile the classes in order, and each holds at most its share of the action
// probabilities plus one class's (a class is never split).
TEST(ClassShards, PartsTileTheClassesAndBalanceTheirProbabilities) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    testing::TinyGameSpec spec;
    spec.users = 3 + seed % 6;
    spec.stages = 3;
    spec.bmax = static_cast<std::int32_t>(seed % 4);
    spec.random_battery = seed % 2 == 0;
    const Scenario s = testing::tiny_scenario(seed, spec);
    const StorageGame game(s);
    std::size_t largest = 0;
    for (std::size_t i = 0; i < game.classes(); ++i) largest = std::max(largest, class_probabilities(game, i));
    for (int parts = 1; parts <= 10; ++parts) {
      const ClassShards shards = shard_classes(game, parts);
      ASSERT_EQ(shards.parts(), parts);
      EXPECT_EQ(shards.first(0), 0u);
      EXPECT_EQ(shards.last(parts - 1), game.classes());
      for (int r = 0; r < parts; ++r) {
        ASSERT_LE(shards.first(r), shards.last(r)) << "seed " << seed << ", " << parts << " parts";
        std::size_t held = 0;
        for (std::size_t i = shards.first(r); i < shards.last(r); ++i) held += class_probabilities(game, i);
        EXPECT_LE(static_cast<double>(held), static_cast<double>(game.probabilities()) / parts + largest)
            << "seed " << seed << ", part " << r << " of " << parts;
      }
    }
  }
}

TEST(ClassShards, OnePartHoldsEveryClassAndSharingIsNothing) {
  const Scenario s = testing::tiny_scenario(5, {});
  const StorageGame game(s);
  const ClassShards shards = process_shards(game);  // a test is one process
  EXPECT_EQ(shards.bounds, (std::vector<std::size_t>{0, game.classes()}));
  Policy policy = Policy::uniform(game);
  const std::vector<double> before = policy.probability;
  share_policy(processes(), shards, game, policy);
  EXPECT_EQ(policy.probability, before);
}

}  // namespace
}  // namespace smg
