#include "smg/storage_game/class_shards.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "storage_test_games.hpp"
#include "smg/storage_game/demand_exchange.hpp"
#include "smg/util/error.hpp"
#include "smg/util/random.hpp"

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

/// Process `rank` of a group of `size` whose other processes' parts are `others` (the whole
/// data as they hold it): all_gather puts this process's part among them, as MPI would.
class OtherProcesses final : public ProcessGroup {
 public:
  OtherProcesses(int rank, int size, std::vector<double> others) : rank_(rank), size_(size), others_(std::move(others)) {}
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void all_gather(std::span<const double> mine, std::span<const std::size_t> counts,
                  std::span<double> all) const override {
    ASSERT_EQ(all.size(), others_.size());
    std::size_t at = 0;
    for (int r = 0; r < rank_; ++r) at += counts[static_cast<std::size_t>(r)];
    ASSERT_EQ(mine.size(), counts[static_cast<std::size_t>(rank_)]);
    const std::vector<double> copy(mine.begin(), mine.end());  // mine may alias all
    std::copy(others_.begin(), others_.end(), all.begin());
    std::copy(copy.begin(), copy.end(), all.begin() + static_cast<std::ptrdiff_t>(at));
  }
  [[noreturn]] void abort(int) const override { throw InternalError("abort"); }
  void sum(std::span<std::int64_t>) const override { throw InternalError("sum"); }
  void gather_to_root(std::span<const std::byte>, std::span<const std::size_t>, std::span<std::byte>) const override {
    throw InternalError("gather_to_root");
  }

 private:
  int rank_, size_;
  std::vector<double> others_;
};

// Each process gives only its classes; the totals are the sum of every class's in class
// order, bit for bit, whichever process this is (numbers of very different magnitudes).
TEST(ClassShards, ProcessExchangeTotalsAreTheSumOverEveryProcessesClassesInClassOrder) {
  constexpr std::size_t kClasses = 17, kEntries = 5;
  Rng rng(31);
  std::vector<double> x(kClasses * kEntries);
  for (double& v : x) v = (rng.uniform01() - 0.3) * std::pow(10.0, static_cast<double>(rng.uniform_int(-8, 8)));
  std::vector<double> expected(kEntries, 0.0);
  for (std::size_t c = 0; c < kClasses; ++c)
    for (std::size_t e = 0; e < kEntries; ++e) expected[e] += x[c * kEntries + e];
  const ClassShards shards{{0, 4, 4, 11, kClasses}};  // an empty part too
  for (int rank = 0; rank < shards.parts(); ++rank) {
    std::vector<double> others = x;
    const std::size_t first = shards.first(rank), last = shards.last(rank);
    std::fill(others.begin() + static_cast<std::ptrdiff_t>(first * kEntries),
              others.begin() + static_cast<std::ptrdiff_t>(last * kEntries), -1e300);  // not this process's to give
    const OtherProcesses group(rank, shards.parts(), others);
    ProcessDemandExchange exchange(group, shards);
    const ClassBlock mine{first, last - first,
                          std::span<const double>(x.data() + first * kEntries, (last - first) * kEntries)};
    std::vector<double> totals(kEntries, -1.0);
    exchange.total_demand(kClasses, std::span(&mine, 1), totals);
    EXPECT_EQ(totals, expected) << "process " << rank;
    const ClassBlock not_mine{0, kClasses, x};
    if (last - first != kClasses) {
      EXPECT_THROW(exchange.total_demand(kClasses, std::span(&not_mine, 1), totals), InternalError);
    }
  }
}

}  // namespace
}  // namespace smg
