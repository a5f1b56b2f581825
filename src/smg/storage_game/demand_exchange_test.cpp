#include "smg/storage_game/demand_exchange.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "threaded_processes.hpp"
#include "smg/util/error.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

/// class-major contributions of very different magnitudes and both signs, where the order of
/// plain additions would change the rounding.
std::vector<double> contributions(std::size_t classes, std::size_t entries, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> x(classes * entries);
  for (double& v : x) v = (rng.uniform01() - 0.3) * std::pow(10.0, static_cast<double>(rng.uniform_int(-8, 8)));
  return x;
}

/// Entry e's sum with a long double compensated (Neumaier) sum: a reference far more accurate
/// than a double's rounding, computed without the exchange.
double accurate_sum(const std::vector<double>& x, std::size_t entries, std::size_t e) {
  long double sum = 0, compensation = 0;
  for (std::size_t k = e; k < x.size(); k += entries) {
    const long double v = x[k], t = sum + v;
    compensation += std::fabs(sum) >= std::fabs(v) ? (sum - t) + v : (v - t) + sum;
    sum = t;
  }
  return static_cast<double>(sum + compensation);
}

// Totals over classes have the same bytes for every partition of the classes into blocks, in
// any order, and are the sum to within one rounding.
TEST(DemandExchange, TotalsDoNotDependOnThePartitionOfTheClassesAndAreAccurate) {
  constexpr std::size_t kClasses = 23, kEntries = 7;
  const std::vector<double> x = contributions(kClasses, kEntries, 17);
  std::vector<double> whole(kEntries, -1.0);
  const ClassBlock all{0, kClasses, x};
  DemandExchange exchange(kClasses);
  exchange.total_demand(kClasses, std::span(&all, 1), whole);
  for (std::size_t e = 0; e < kEntries; ++e) {
    const double reference = accurate_sum(x, kEntries, e);
    EXPECT_LE(std::abs(whole[e] - reference), std::abs(reference) * 0x1p-52) << "entry " << e;
  }
  Rng rng(5);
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
    EXPECT_EQ(totals, whole) << "trial " << trial << ", " << blocks.size() << " blocks";
  }
}

// Terms on the grid (here multiples of 2^−40 below 2^56) are summed exactly, where plain
// additions in class order lose them: 1e16 + 1 rounds to 1e16.
TEST(DemandExchange, TermsOnTheGridAreSummedExactly) {
  const std::vector<double> x{1e16, 0.5, 1, 0.25, -1e16, 0x1p-40, 3, 0};  // 4 classes × 2 entries
  std::vector<double> totals(2, -1.0);
  const ClassBlock all{0, 4, x};
  DemandExchange(4).total_demand(4, std::span(&all, 1), totals);
  EXPECT_EQ(totals[0], 4.0);  // 1e16 + 1 − 1e16 + 3
  EXPECT_EQ(totals[1], 0.75 + 0x1p-40);
  double in_order = 0;
  for (std::size_t c = 0; c < 4; ++c) in_order += x[2 * c];
  EXPECT_NE(in_order, 4.0);  // what the exchange avoids
  const std::vector<double> zeros(6, 0.0);
  const ClassBlock none{0, 3, zeros};
  std::vector<double> three(2, -1.0);
  DemandExchange(3).total_demand(3, std::span(&none, 1), three);
  EXPECT_EQ(three, std::vector<double>(2, 0.0));
}

TEST(DemandExchange, BlocksThatDoNotTileTheClassesAreABug) {
  std::vector<double> x(4 * 2, 1.0), totals(2);
  DemandExchange exchange(4);
  const std::vector<ClassBlock> gap{{0, 1, std::span<const double>(x.data(), 2)},
                                    {2, 2, std::span<const double>(x.data() + 4, 4)}};
  EXPECT_THROW(exchange.total_demand(4, gap, totals), InternalError);
  const std::vector<ClassBlock> short_cover{{0, 3, std::span<const double>(x.data(), 6)}};
  EXPECT_THROW(exchange.total_demand(4, short_cover, totals), InternalError);
  const std::vector<ClassBlock> wrong_size{{0, 4, std::span<const double>(x.data(), 6)}};
  EXPECT_THROW(exchange.total_demand(4, wrong_size, totals), InternalError);
  EXPECT_THROW(exchange.total_demand(5, std::span<const ClassBlock>(), totals), InternalError);
  x[3] = std::nan("");
  const ClassBlock all{0, 4, x};
  EXPECT_THROW(exchange.total_demand(4, std::span(&all, 1), totals), InternalError);
}

// Across R "processes" (threads, tests/threaded_processes.hpp), each giving only its part of
// the classes (an empty part among them), the totals have the bits of one process's.
TEST(DemandExchange, ProcessesGiveTheTotalsOfOneProcessBitForBit) {
  constexpr std::size_t kClasses = 17, kEntries = 5;
  const std::vector<double> x = contributions(kClasses, kEntries, 31);
  std::vector<double> alone(kEntries);
  const ClassBlock all{0, kClasses, x};
  DemandExchange(kClasses).total_demand(kClasses, std::span(&all, 1), alone);
  for (const ClassShards& shards : {ClassShards{{0, 9, kClasses}}, ClassShards{{0, 4, 4, 11, kClasses}},
                                    ClassShards{{0, 1, 2, 3, 5, 8, 13, kClasses}}}) {
    std::vector<std::vector<double>> totals(static_cast<std::size_t>(shards.parts()));
    testing::run_processes(shards.parts(), [&](const ProcessGroup& group, int r) {
      DemandExchange exchange(group, shards);
      const std::size_t first = shards.first(r), last = shards.last(r);
      const ClassBlock mine{first, last - first,
                            std::span<const double>(x.data() + first * kEntries, (last - first) * kEntries)};
      std::vector<double>& out = totals[static_cast<std::size_t>(r)];
      out.assign(kEntries, -1.0);
      exchange.total_demand(kClasses, std::span(&mine, 1), out);
    });
    for (int r = 0; r < shards.parts(); ++r)
      EXPECT_EQ(totals[static_cast<std::size_t>(r)], alone) << "process " << r << " of " << shards.parts();
  }
}

}  // namespace
}  // namespace smg
