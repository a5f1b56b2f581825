#include "smg/storage_game/demand_exchange.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "smg/util/error.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

// Totals over classes have the same bytes for every partition of the classes into blocks, in
// any order: they are added in class order (here numbers of very different magnitudes, where
// another order would round differently).
TEST(DemandExchange, TotalsDoNotDependOnThePartitionOfTheClasses) {
  constexpr std::size_t kClasses = 23, kEntries = 7;
  Rng rng(17);
  std::vector<double> x(kClasses * kEntries);
  for (double& v : x) v = (rng.uniform01() - 0.3) * std::pow(10.0, static_cast<double>(rng.uniform_int(-8, 8)));
  std::vector<double> in_order(kEntries, 0.0);
  for (std::size_t c = 0; c < kClasses; ++c)
    for (std::size_t e = 0; e < kEntries; ++e) in_order[e] += x[c * kEntries + e];
  LocalDemandExchange exchange;
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<ClassBlock> blocks;
    for (std::size_t first = 0; first < kClasses;) {
      const auto count = std::min<std::size_t>(kClasses - first, static_cast<std::size_t>(rng.uniform_int(0, 6)));
      blocks.push_back({first, count, std::span<const double>(x.data() + first * kEntries, count * kEntries)});
      first += count;
    }
    for (std::size_t k = blocks.size() - 1; k > 0; --k)
      std::swap(blocks[k], blocks[static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(k)))]);
    std::vector<double> totals(kEntries, -1.0);
    exchange.total_demand(kClasses, blocks, totals);
    EXPECT_EQ(totals, in_order) << "trial " << trial << ", " << blocks.size() << " blocks";
  }
}

TEST(DemandExchange, BlocksThatDoNotTileTheClassesAreABug) {
  std::vector<double> x(4 * 2, 1.0), totals(2);
  LocalDemandExchange exchange;
  const std::vector<ClassBlock> gap{{0, 1, std::span<const double>(x.data(), 2)},
                                    {2, 2, std::span<const double>(x.data() + 4, 4)}};
  EXPECT_THROW(exchange.total_demand(4, gap, totals), InternalError);
  const std::vector<ClassBlock> short_cover{{0, 3, std::span<const double>(x.data(), 6)}};
  EXPECT_THROW(exchange.total_demand(4, short_cover, totals), InternalError);
  const std::vector<ClassBlock> wrong_size{{0, 4, std::span<const double>(x.data(), 6)}};
  EXPECT_THROW(exchange.total_demand(4, wrong_size, totals), InternalError);
}

}  // namespace
}  // namespace smg
