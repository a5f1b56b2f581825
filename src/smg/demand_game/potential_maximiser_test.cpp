#include "smg/demand_game/potential_maximiser.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <limits>

#include "random_games.hpp"
#include "threaded_processes.hpp"
#include "smg/demand_game/stage_game.hpp"

namespace smg {
namespace {

using testing::for_each_profile;
using testing::random_population;

// Coefficients as a scenario would give them: random α, β, γ and renewable energy e.
StageCoefficients random_scenario_coefficients(Rng& rng, std::size_t n) {
  PricingRule rule{0.5 + 30 * rng.uniform01(), 0.5 + 30 * rng.uniform01(), 0.5 + 2 * rng.uniform01(),
                   0.5 + 2 * rng.uniform01()};
  return rule.coefficients(0, 0, 40 * rng.uniform01(), n);
}

TEST(PotentialMaximiser, EqualsTheMaximumOverEveryProfileOnSmallGames) {
  Rng rng(31337);
  int games = 0;
  for (int trial = 0; trial < 600; ++trial) {
    const auto n = static_cast<std::size_t>(rng.uniform_int(1, 5));
    Population p = random_population(rng, n, 5);
    if (trial % 3 == 0)  // many exact ties in θ
      for (double& theta : p.theta) theta = 1.0 + 0.5 * static_cast<double>(rng.uniform_int(0, 1));
    const StageCoefficients c = trial % 2 ? random_scenario_coefficients(rng, n) : testing::random_coefficients(rng);
    const StageGame g(p, c);
    double best = -std::numeric_limits<double>::infinity();
    for_each_profile(p, [&](const std::vector<std::int32_t>& d) { best = std::max(best, g.potential(d)); });

    const PotentialMaximiser maximiser(p);
    std::vector<std::int32_t> d(n);
    const std::int64_t total = maximiser.profile(c, d);
    EXPECT_NEAR(g.potential(d), best, 1e-9) << "trial " << trial;
    EXPECT_EQ(total, StageGame::total(d));
    EXPECT_EQ(maximiser.total(c), total);
    EXPECT_LE(g.ne_gap(d), 1e-12) << "trial " << trial;
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_GE(d[i], p.dmin[i]);
      EXPECT_LE(d[i], p.dmax[i]);
    }
    ++games;
  }
  EXPECT_EQ(games, 600);
}

// The greedy of docs/model.md 3.7 written naively: scan all users for the unit with the largest
// change of φ, ties to the lower index, while the change is > 0.
std::vector<std::int32_t> naive_greedy(const Population& p, StageCoefficients c) {
  std::vector<std::int32_t> d(p.dmin.begin(), p.dmin.end());
  double D = static_cast<double>(StageGame::total(d));
  while (true) {
    std::size_t best = p.size();
    double best_change = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (d[i] == p.dmax[i]) continue;
      const double change = (p.theta[i] - c.b) - c.a * (d[i] + D + 1);
      if (change > best_change) best = i, best_change = change;
    }
    if (best == p.size()) return d;
    ++d[best];
    ++D;
  }
}

TEST(PotentialMaximiser, MatchesTheNaiveGreedyOnLargerGames) {
  Rng rng(5);
  for (int trial = 0; trial < 60; ++trial) {
    const auto n = static_cast<std::size_t>(rng.uniform_int(20, 300));
    Population p = random_population(rng, n, 8);
    if (trial % 2 == 0)
      for (double& theta : p.theta) theta = 0.9 + 0.1 * static_cast<double>(rng.uniform_int(0, 6));
    const StageCoefficients c = random_scenario_coefficients(rng, n);
    const StageGame g(p, c);
    const std::vector<std::int32_t> expected = naive_greedy(p, c);
    std::vector<std::int32_t> d(n);
    PotentialMaximiser(p).profile(c, d);
    EXPECT_EQ(StageGame::total(d), StageGame::total(expected)) << "trial " << trial;
    EXPECT_NEAR(g.potential(d), g.potential(expected), 1e-9 * (1 + std::abs(g.potential(expected))));
    EXPECT_LE(g.ne_gap(d), 1e-9);
  }
}

// Users in groups of equal D_i (several classes), θ spread, clustered or tied, D up to
// `width` levels, and a price slope from `a_range`: wide D with a·|D| far below or above
// the θ spread takes the band-by-user and the level-by-level counts respectively.
Population grouped_population(Rng& rng, std::size_t n, int width, int theta_kind) {
  Population p;
  const int groups = static_cast<int>(rng.uniform_int(1, 3));
  std::vector<std::pair<std::int32_t, std::int32_t>> ranges;
  for (int g = 0; g < groups; ++g) {
    const auto lo = static_cast<std::int32_t>(rng.uniform_int(0, 3));
    ranges.push_back({lo, lo + static_cast<std::int32_t>(rng.uniform_int(0, width))});
  }
  for (std::size_t i = 0; i < n; ++i) {
    const auto [lo, hi] = ranges[static_cast<std::size_t>(rng.uniform_int(0, groups - 1))];
    double theta = 0.5 + 2 * rng.uniform01();                                            // spread
    if (theta_kind == 1) theta = 1 + 1e-3 * rng.uniform01();                             // clustered
    if (theta_kind == 2) theta = 1 + 0.25 * static_cast<double>(rng.uniform_int(0, 2));  // tied
    p.theta.push_back(theta);
    p.dmin.push_back(lo);
    p.dmax.push_back(hi);
    p.bmax.push_back(0);
    p.cmax.push_back(hi);
    p.initial_storage.push_back(0);
  }
  return p;
}

TEST(PotentialMaximiser, EqualsAHeapGreedyExactlyForAnyDemandRange) {
  Rng rng(2024);
  for (int trial = 0; trial < 240; ++trial) {
    const auto n = static_cast<std::size_t>(rng.uniform_int(1, 400));
    const int width = trial % 4 == 0 ? 4 : trial % 4 == 1 ? 40 : 1000;
    const int theta_kind = trial % 3;
    const Population p = grouped_population(rng, n, width, theta_kind);
    // Slopes from "a whole unit moves the price a lot" to "a user's demand barely does".
    const double a = std::pow(10.0, -6 + 6 * rng.uniform01());
    const StageCoefficients c{a, 0.5 * rng.uniform01() + (theta_kind == 1 ? 0.99 : 0.0)};
    const std::vector<std::int32_t> expected = testing::heap_greedy(p, c);
    std::vector<std::int32_t> d(n);
    const PotentialMaximiser maximiser(p);
    const std::int64_t total = maximiser.profile(c, d);
    ASSERT_EQ(d, expected) << "trial " << trial << ", n " << n << ", width " << width << ", a " << a;
    EXPECT_EQ(total, StageGame::total(expected));
    EXPECT_EQ(maximiser.total(c), total);
  }
}

// Wide ranges D_i with a·|D_i| of the order of the θ spread: a band of hundreds of users takes
// part of its units at the threshold, where M is searched on the unit count with bounds from
// prefix sums of θ.
TEST(PotentialMaximiser, EqualsAHeapGreedyExactlyWhenManyUsersTakePartOfAWideRange) {
  Rng rng(1313);
  for (int trial = 0; trial < 24; ++trial) {
    const auto n = static_cast<std::size_t>(rng.uniform_int(500, 3000));
    const int theta_kind = trial % 3;
    const Population p = grouped_population(rng, n, 1000, theta_kind);
    // a·1000 from a tenth to ten times the θ spread (2, 1e-3 or 0.5 by kind).
    const double spread = theta_kind == 0 ? 2 : theta_kind == 1 ? 1e-3 : 0.5;
    const double a = spread / 1000 * std::pow(10.0, -1 + 2 * rng.uniform01());
    const StageCoefficients c{a, (theta_kind == 1 ? 0.99 : 0.3) + 0.2 * spread * rng.uniform01() -
                                     a * static_cast<double>(n) * 10 * rng.uniform01()};
    const std::vector<std::int32_t> expected = testing::heap_greedy(p, c);
    std::vector<std::int32_t> d(n);
    const PotentialMaximiser maximiser(p);
    const std::int64_t total = maximiser.profile(c, d);
    ASSERT_EQ(d, expected) << "trial " << trial << ", n " << n << ", a " << a << ", b " << c.b;
    EXPECT_EQ(total, StageGame::total(expected));
    EXPECT_EQ(maximiser.total(c), total);
  }
}

TEST(PotentialMaximiser, CountsUnitsAboveAnyValueExactly) {
  Rng rng(77);
  for (int trial = 0; trial < 120; ++trial) {
    const auto n = static_cast<std::size_t>(rng.uniform_int(1, 300));
    const Population p = grouped_population(rng, n, trial % 2 ? 1000 : 6, trial % 3);
    const double a = std::pow(10.0, -5 + 5 * rng.uniform01());
    const PotentialMaximiser maximiser(p);
    for (int probe = 0; probe < 20; ++probe) {
      // An arbitrary value or exactly the value of some unit (a tie with the threshold).
      const auto i = static_cast<std::size_t>(rng.uniform_int(0, static_cast<std::int64_t>(n) - 1));
      const double x = probe % 2 || p.dmax[i] == p.dmin[i]
                           ? 0.3 + 2.4 * rng.uniform01()
                           : p.theta[i] - a * static_cast<double>(rng.uniform_int(p.dmin[i] + 1, p.dmax[i]));
      std::int64_t expected = 0;
      for (std::size_t j = 0; j < n; ++j)
        for (std::int32_t q = p.dmin[j] + 1; q <= p.dmax[j]; ++q) expected += p.theta[j] - a * q > x;
      EXPECT_EQ(maximiser.units_above(a, x), expected) << "trial " << trial << " x " << x;
      for (std::size_t j = 0; j < n; ++j) {
        std::int32_t above = p.dmin[j], at_least = p.dmin[j];
        for (std::int32_t q = p.dmin[j] + 1; q <= p.dmax[j]; ++q) {
          above += p.theta[j] - a * q > x;
          at_least += p.theta[j] - a * q >= x;
        }
        ASSERT_EQ(threshold_demand<false>(p.theta[j], p.dmin[j], p.dmax[j], a, 1 / a, x), above);
        ASSERT_EQ(threshold_demand<true>(p.theta[j], p.dmin[j], p.dmax[j], a, 1 / a, x), at_least);
      }
    }
  }
}

TEST(PotentialMaximiser, ManyIdenticalUsersShareTheTiedUnitsByIndex) {
  // 1000 users with θ = 2, D = {0..3}, a = 0.001, b = 0.0005: every user's q-th unit is
  // worth 2 − 0.001·q; unit m is taken while its value exceeds 0.0005 + 0.001·m. The first
  // 1000 units (q = 1, worth 1.999) are taken, then of the q = 2 units (1.998) only while
  // m ≤ 1997: 998 of them, to users 1..998.
  const Population p = testing::make_population(std::vector<double>(1000, 2.0), std::vector<std::int32_t>(1000, 0),
                                                std::vector<std::int32_t>(1000, 3));
  std::vector<std::int32_t> d(1000);
  EXPECT_EQ(PotentialMaximiser(p).profile({0.001, 0.0005}, d), 1998);
  for (std::size_t i = 0; i < 1000; ++i) EXPECT_EQ(d[i], i < 998 ? 2 : 1) << "user " << i;
  EXPECT_EQ(d, testing::heap_greedy(p, {0.001, 0.0005}));
}

TEST(PotentialMaximiser, IdenticalUsersAtATieAreServedLowerIndexFirst) {
  // Three identical users, θ = 3.5, a = 1, b = 0.5, D = {0..3}: every first unit is worth
  // v = θ − a = 2.5 and is taken while v > b + a·D: at D = 0 and D = 1, not at D = 2
  // (2.5 > 2.5 fails). Two of three equal units go to the two lowest indices.
  const Population p = testing::make_population({3.5, 3.5, 3.5}, {0, 0, 0}, {3, 3, 3});
  std::vector<std::int32_t> d(3);
  EXPECT_EQ(PotentialMaximiser(p).profile({1.0, 0.5}, d), 2);
  EXPECT_EQ(d, (std::vector<std::int32_t>{1, 1, 0}));
  EXPECT_EQ(d, naive_greedy(p, {1.0, 0.5}));
}

TEST(PotentialMaximiser, SingleUserAndFixedDemand) {
  const Population p = testing::make_population({2.0}, {2}, {2});
  std::vector<std::int32_t> d(1);
  EXPECT_EQ(PotentialMaximiser(p).profile({0.3, 0.1}, d), 2);
  EXPECT_EQ(d[0], 2);
}


// Across R "processes" (threads, tests/threaded_processes.hpp), each holding a contiguous
// part of the users (empty parts too), every process finds the serial maximiser's threshold
// exactly: τ, M, and the split of tied units (cut, cut_units, by global user index). Random
// populations with many ties in θ, and with wide ranges D_i (the search on m).
TEST(PotentialMaximiser, AcrossProcessesEveryProcessFindsTheSerialThresholdExactly) {
  Rng rng(2026);
  int splits = 0, wide = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const auto n = static_cast<std::size_t>(rng.uniform_int(1, 3000));
    const int levels = trial % 3 == 0 ? 200 : 6;  // wide classes (> 16 levels) every third trial
    Population p = random_population(rng, n, levels, trial % 2 == 0);
    if (trial % 2 == 1)  // many exact ties in θ
      for (double& theta : p.theta) theta = 1.0 + 0.25 * static_cast<double>(rng.uniform_int(0, 3));
    std::vector<StageCoefficients> cs;
    for (int k = 0; k < 6; ++k)
      cs.push_back(k % 2 ? random_scenario_coefficients(rng, n) : testing::random_coefficients(rng));
    const PotentialMaximiser serial(p);
    std::vector<PotentialMaximiser::Threshold> expected;
    for (const StageCoefficients& c : cs) expected.push_back(serial.threshold(c));
    const int R = static_cast<int>(rng.uniform_int(2, 4));
    // Random contiguous parts, an empty one now and then.
    std::vector<std::int64_t> cuts{0, static_cast<std::int64_t>(n)};
    for (int r = 1; r < R; ++r) cuts.push_back(rng.uniform_int(0, static_cast<std::int64_t>(n)));
    std::sort(cuts.begin(), cuts.end());
    std::vector<std::vector<PotentialMaximiser::Threshold>> found(static_cast<std::size_t>(R));
    std::vector<std::int64_t> totals(static_cast<std::size_t>(R));
    testing::run_processes(R, [&](const ProcessGroup& group, int r) {
      const auto k = static_cast<std::size_t>(r);
      const PotentialMaximiser part(p, group, {cuts[k], cuts[k + 1] - cuts[k]});
      for (const StageCoefficients& c : cs) found[k].push_back(part.threshold(c));
      totals[k] = part.total(cs[0]);
    });
    for (std::size_t c = 0; c < cs.size(); ++c) {
      const PotentialMaximiser::Threshold& want = expected[c];
      splits += want.cut < n;
      wide += levels > 16;
      for (int r = 0; r < R; ++r) {
        const PotentialMaximiser::Threshold& got = found[static_cast<std::size_t>(r)][c];
        SCOPED_TRACE(::testing::Message() << "trial " << trial << ", game " << c << ", process " << r << " of " << R);
        EXPECT_EQ(got.total, want.total);
        EXPECT_EQ(std::bit_cast<std::uint64_t>(got.tau), std::bit_cast<std::uint64_t>(want.tau));
        EXPECT_EQ(got.cut, want.cut);
        EXPECT_EQ(got.cut_units, want.cut_units);
      }
    }
    for (int r = 0; r < R; ++r) EXPECT_EQ(totals[static_cast<std::size_t>(r)], serial.total(cs[0]));
  }
  EXPECT_GT(splits, 5);  // tied units split inside a part, not only "every tied unit taken"
  EXPECT_GT(wide, 5);
}

}  // namespace
}  // namespace smg
