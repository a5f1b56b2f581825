#include "smg/storage_game/policy_blocks.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "storage_test_games.hpp"
#include "threaded_processes.hpp"

namespace smg {
namespace {

// Rank 0 reads every class once, in class order, as blocks of whole classes: its own classes
// first, then each other process's in blocks of at most `round` numbers (one class when a
// class has more), and never holds more of the others' than one block. Brute force against the
// whole policy (numbers that say where they are, not probabilities: the blocks only copy).
TEST(PolicyBlocks, RankZeroReadsEveryClassInOrderHoldingItsOwnAndOneBlock) {
  testing::TinyGameSpec spec{23, 3, 2, 0, 2, 2, 3, true, false};
  spec.random_battery = true;  // rate limits: classes of different sizes
  const StorageGame game(testing::tiny_scenario(3, spec));
  ASSERT_EQ(game.classes(), 23u);
  Policy whole;
  whole.probability.resize(game.probabilities());
  for (std::size_t k = 0; k < whole.probability.size(); ++k) whole.probability[k] = 0.25 + static_cast<double>(k);
  std::size_t largest_class = 0;
  for (std::size_t i = 0; i < game.classes(); ++i) largest_class = std::max(largest_class, game.class_probabilities(i));
  for (const ClassShards& shards : {shard_classes(game, 1), shard_classes(game, 3), ClassShards{{0, 4, 4, 17, 23}}})
    for (const std::size_t round : {std::size_t{1}, largest_class, 3 * largest_class, PolicyBlocks::kRound}) {
      const int R = shards.parts();
      std::vector<double> read;  // rank 0's blocks, joined
      std::vector<PolicyBlock> blocks;
      std::size_t largest = 0;
      int calls_elsewhere = 0;
      testing::run_processes(R, [&](const ProcessGroup& group, int r) {
        const std::size_t first = shards.first(r), last = shards.last(r);
        Policy part;
        part.probability.assign(whole.probability.begin() + static_cast<std::ptrdiff_t>(game.probabilities_of(0, first)),
                                whole.probability.begin() + static_cast<std::ptrdiff_t>(game.probabilities_of(0, last)));
        const PolicyBlocks source(group, shards, game, part, round);
        EXPECT_EQ(source.reads(), r == 0);
        source.each([&](const PolicyBlock& b) {
          if (r != 0) {
            ++calls_elsewhere;
            return;
          }
          const std::size_t n = game.probabilities_of(b.first, b.last);
          ASSERT_GE(b.policy->probability.size(), n);
          read.insert(read.end(), b.policy->probability.begin(),
                      b.policy->probability.begin() + static_cast<std::ptrdiff_t>(n));
          for (std::size_t i = b.first; i < b.last; ++i)  // at() finds class i's entries
            EXPECT_EQ(*b.at(game, i, 0, 0, 0), whole.probability[game.probability_index(i, 0, 0, 0)]);
          blocks.push_back({b.first, b.last, nullptr});
        });
        if (r == 0) largest = source.largest_block();
      });
      EXPECT_EQ(calls_elsewhere, 0);
      EXPECT_EQ(read, whole.probability) << R << " processes, rounds of " << round;
      ASSERT_FALSE(blocks.empty());
      EXPECT_EQ(blocks.front().first, 0u);
      EXPECT_EQ(blocks.back().last, game.classes());
      std::size_t received = 0;
      for (std::size_t k = 0; k < blocks.size(); ++k) {
        if (k > 0) EXPECT_EQ(blocks[k].first, blocks[k - 1].last);
        EXPECT_LT(blocks[k].first, blocks[k].last);
        const bool own = k == 0 && shards.last(0) > 0;  // rank 0's own classes: one block, not received
        if (own) {
          EXPECT_EQ(blocks[k].last, shards.last(0));
          continue;
        }
        const std::size_t n = game.probabilities_of(blocks[k].first, blocks[k].last);
        EXPECT_TRUE(n <= round || blocks[k].last == blocks[k].first + 1) << "block of " << n << " numbers";
        received = std::max(received, n);
      }
      EXPECT_EQ(largest, R == 1 ? 0 : received);
      EXPECT_LE(largest, std::max(round, largest_class));
    }
}

TEST(PolicyBlocks, AWholePolicyIsOneBlock) {
  const StorageGame game(testing::tiny_scenario(5, {4, 2, 2, 0, 1, 1, 2, false, false}));
  const Policy policy = Policy::uniform(game);
  const PolicyBlocks blocks(game, policy);
  EXPECT_TRUE(blocks.reads());
  int calls = 0;
  blocks.each([&](const PolicyBlock& b) {
    ++calls;
    EXPECT_EQ(b.first, 0u);
    EXPECT_EQ(b.last, game.classes());
    EXPECT_EQ(b.policy, &policy);
  });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(blocks.largest_block(), 0u);
}

}  // namespace
}  // namespace smg
