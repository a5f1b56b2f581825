#include "smg/util/reproducible_sum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "threaded_processes.hpp"
#include "smg/util/error.hpp"
#include "smg/util/parallel_for.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

std::vector<double> sums(const ProcessGroup& group, std::span<const std::span<const double>> parts,
                         std::size_t entries) {
  std::vector<double> totals(entries, -1.0);
  reproducible_sums(group, parts, totals);
  return totals;
}

// Against an exact sum: the terms are whole multiples of 2^−44 below 2^8, so the sum of 1,000 of
// them needs at most 62 bits and a long double (64) holds it exactly; they also lie on the
// exchange's grid, so its result must be that exact sum correctly rounded.
TEST(ReproducibleSum, IsTheSumToOneRoundingForAnyRowsAndParts) {
  constexpr std::size_t kEntries = 3, kRows = 1000;
  Rng rng(11);
  std::vector<double> x(kRows * kEntries);
  for (double& v : x)
    v = std::ldexp(static_cast<double>(rng.uniform_int(-(std::int64_t{1} << 40), std::int64_t{1} << 40)),
                   static_cast<int>(rng.uniform_int(-44, -32)));
  const std::span<const double> one(x);
  const std::vector<double> whole = sums(one_process(), std::span(&one, 1), kEntries);
  for (std::size_t e = 0; e < kEntries; ++e) {
    long double exact = 0;
    for (std::size_t j = 0; j < kRows; ++j) exact += x[j * kEntries + e];
    EXPECT_EQ(whole[e], static_cast<double>(exact)) << "entry " << e;
  }
  // Rows dealt to 1..4 "processes" in several parts each: the same bits.
  for (int R = 1; R <= 4; ++R) {
    std::vector<std::vector<double>> got(static_cast<std::size_t>(R));
    testing::run_processes(R, [&](const ProcessGroup& group, int r) {
      std::vector<std::span<const double>> parts;
      for (std::size_t j = static_cast<std::size_t>(r) * 7; j < kRows; j += static_cast<std::size_t>(R) * 7)
        parts.push_back(std::span<const double>(x).subspan(j * kEntries, std::min<std::size_t>(7, kRows - j) * kEntries));
      got[static_cast<std::size_t>(r)] = sums(group, parts, kEntries);
    });
    for (int r = 0; r < R; ++r) EXPECT_EQ(got[static_cast<std::size_t>(r)], whole) << r << " of " << R;
  }
}

// Enough terms for threads (chunks of rows): the same bits for 1, 2 and 3 threads.
TEST(ReproducibleSum, HasTheSameBitsForAnyNumberOfThreads) {
  constexpr std::size_t kEntries = 24, kRows = 5000;
  Rng rng(3);
  std::vector<double> x(kRows * kEntries);
  for (double& v : x) v = (rng.uniform01() - 0.2) * std::pow(10.0, static_cast<double>(rng.uniform_int(-6, 6)));
  const std::span<const double> one(x);
  const int threads = parallel_threads();
  set_parallel_threads(1);
  const std::vector<double> serial = sums(one_process(), std::span(&one, 1), kEntries);
  for (int t : {2, 3}) {
    set_parallel_threads(t);
    EXPECT_EQ(sums(one_process(), std::span(&one, 1), kEntries), serial) << t << " threads";
  }
  set_parallel_threads(threads);
}

TEST(ReproducibleSum, HandlesTheExtremesOfTheDoubles) {
  const double tiny = std::numeric_limits<double>::denorm_min(), huge = 0x1p1000;
  const std::vector<double> x{tiny, huge, 0, tiny, huge, -0.0, 3 * tiny, -huge, 0};  // 3 rows × 3 entries
  const std::span<const double> one(x);
  const std::vector<double> totals = sums(one_process(), std::span(&one, 1), 3);
  EXPECT_EQ(totals[0], 5 * tiny);
  EXPECT_EQ(totals[1], huge);
  EXPECT_EQ(totals[2], 0.0);
  EXPECT_EQ(sums(one_process(), {}, 2), std::vector<double>(2, 0.0));
}

TEST(ReproducibleSum, RefusesPartsOfTheWrongShapeAndNonFiniteTerms) {
  const std::vector<double> five(5, 1.0), nan{1.0, std::nan("")};
  std::vector<double> totals(2);
  const std::span<const double> odd(five), bad(nan);
  EXPECT_THROW(reproducible_sums(one_process(), std::span(&odd, 1), totals), InternalError);
  EXPECT_THROW(reproducible_sums(one_process(), std::span(&bad, 1), totals), InternalError);
  const std::vector<double> inf{std::numeric_limits<double>::infinity(), 0};
  const std::span<const double> infinite(inf);
  EXPECT_THROW(reproducible_sums(one_process(), std::span(&infinite, 1), totals), InternalError);
}

}  // namespace
}  // namespace smg
