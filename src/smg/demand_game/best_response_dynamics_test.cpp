// Best-response dynamics of a general game on tiny two-tier games, against brute force: when it
// converges its profile is one of the pure Nash equilibria found by enumerating every profile
// (and its NE gap is 0); on a game without any pure NE (found by enumeration here, not assumed)
// it stops, by the cap or by the repeated profile, unconverged, with the NE gap > 0 it reports.
#include "smg/demand_game/best_response_dynamics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <set>
#include <unordered_map>
#include <vector>

#include "smg/util/error.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

struct TinyGame {
  Population users;
  std::vector<TwoTierPrice> stages;
  std::vector<double> weights;
};

double price(const TwoTierPrice& p, std::int64_t D) {  // the definition, written out again
  const double d = static_cast<double>(D);
  return d <= p.threshold ? p.b + p.a * d : p.b + p.a * p.threshold + p.a_high * (d - p.threshold);
}

double payoff(const Population& users, const TwoTierPrice& p, std::size_t i, const std::vector<std::int32_t>& d) {
  std::int64_t D = 0;
  for (std::int32_t x : d) D += x;
  return (users.theta[i] - price(p, D)) * d[i];
}

std::vector<std::vector<std::int32_t>> all_profiles(const Population& users) {
  std::vector<std::vector<std::int32_t>> out{{}};
  for (std::size_t i = 0; i < users.size(); ++i) {
    std::vector<std::vector<std::int32_t>> next;
    for (const auto& q : out)
      for (std::int32_t x = users.dmin[i]; x <= users.dmax[i]; ++x) {
        next.push_back(q);
        next.back().push_back(x);
      }
    out = std::move(next);
  }
  return out;
}

double brute_force_gap(const Population& users, const TwoTierPrice& p, const std::vector<std::int32_t>& d) {
  double gap = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    std::vector<std::int32_t> e = d;
    for (std::int32_t x = users.dmin[i]; x <= users.dmax[i]; ++x) {
      e[i] = x;
      gap = std::max(gap, payoff(users, p, i, e) - payoff(users, p, i, d));
    }
  }
  return gap;
}

// Every pure NE by definition: no user gains anything by a unilateral change.
std::set<std::vector<std::int32_t>> pure_equilibria(const Population& users, const TwoTierPrice& p) {
  std::set<std::vector<std::int32_t>> out;
  for (const auto& d : all_profiles(users))
    if (brute_force_gap(users, p, d) <= 1e-12) out.insert(d);
  return out;
}

std::vector<std::int32_t> stage_profile(const BestResponseDynamicsResult& r, std::size_t s, std::size_t n) {
  const auto first = r.demands.begin() + static_cast<std::ptrdiff_t>(s * n);
  return {first, first + static_cast<std::ptrdiff_t>(n)};
}

TinyGame random_game(Rng& rng) {
  TinyGame g;
  const auto n = static_cast<std::size_t>(rng.uniform_int(2, 3));
  const auto hi = static_cast<std::int32_t>(rng.uniform_int(2, 3));
  for (std::size_t i = 0; i < n; ++i) {
    g.users.theta.push_back(0.5 + 2.5 * rng.uniform01());
    g.users.dmin.push_back(0);
    g.users.dmax.push_back(hi);
  }
  const auto S = static_cast<std::size_t>(rng.uniform_int(1, 3));
  for (std::size_t s = 0; s < S; ++s) {
    const double a = 0.05 + rng.uniform01();
    g.stages.push_back({a, rng.uniform01(), static_cast<double>(rng.uniform_int(0, static_cast<std::int64_t>(n) * hi)),
                        0.01 + 2 * rng.uniform01()});
    g.weights.push_back(1.0 / static_cast<double>(S));
  }
  return g;
}

TEST(BestResponseDynamics, AConvergedProfileIsABruteForcePureNashEquilibriumWithGapZero) {
  Rng rng(31337);
  int converged = 0, unconverged = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const TinyGame g = random_game(rng);
    FipOptions options;
    options.seed = static_cast<std::uint64_t>(trial);
    options.tolerance = 0;  // every positive gain moves: a converged profile is an exact NE
    options.max_iterations = 1000;
    const BestResponseDynamicsResult r = run_best_response_dynamics(g.users, g.stages, g.weights, options);
    const std::size_t n = g.users.size();
    double largest = 0;
    for (std::size_t s = 0; s < g.stages.size(); ++s) {
      const std::vector<std::int32_t> d = stage_profile(r, s, n);
      largest = std::max(largest, brute_force_gap(g.users, g.stages[s], d));
      if (r.trace.converged) {
        EXPECT_TRUE(pure_equilibria(g.users, g.stages[s]).contains(d)) << "trial " << trial << " stage " << s;
      }
    }
    EXPECT_NEAR(r.ne_gap, largest, 1e-12) << "trial " << trial << ": the reported gap is the brute-force one";
    if (r.trace.converged) {
      EXPECT_EQ(r.ne_gap, 0.0);
      ++converged;
    } else {
      EXPECT_GT(r.ne_gap, 0.0);
      ++unconverged;
    }
  }
  EXPECT_GT(converged, 200);  // most tiny games have a pure NE that the dynamics reach
}

TEST(BestResponseDynamics, ConvexTwoTierGamesConvergeForEverySeed) {
  // α_high > α (a_high > a): the price is convex, best responses fall as the others' demand
  // rises (strategic substitutes), and every game here has a pure NE that the dynamics reach.
  Rng rng(8080);
  for (int trial = 0; trial < 200; ++trial) {
    TinyGame g = random_game(rng);
    for (TwoTierPrice& p : g.stages) p.a_high = p.a + 0.01 + 2 * rng.uniform01();
    FipOptions options;
    options.seed = static_cast<std::uint64_t>(trial);
    options.tolerance = 0;
    const BestResponseDynamicsResult r = run_best_response_dynamics(g.users, g.stages, g.weights, options);
    ASSERT_TRUE(r.trace.converged) << "trial " << trial;
    for (std::size_t s = 0; s < g.stages.size(); ++s)
      EXPECT_TRUE(pure_equilibria(g.users, g.stages[s]).contains(stage_profile(r, s, g.users.size())));
  }
}

// Searched with a fixed seed (2 users, D_i = {0, 1, 2}, a concave two-tier price: α_high < α);
// the test checks by enumeration that no pure profile is a Nash equilibrium.
TinyGame game_without_pure_equilibrium() {
  TinyGame g;
  g.users.theta = {1.7, 1.54};
  g.users.dmin = {0, 0};
  g.users.dmax = {2, 2};
  g.stages = {{0.67, 0.09, 2.0, 0.13}};
  g.weights = {1.0};
  return g;
}

TEST(BestResponseDynamics, AGameWithoutAPureEquilibriumStopsUnconvergedWithItsGap) {
  const TinyGame g = game_without_pure_equilibrium();
  ASSERT_TRUE(pure_equilibria(g.users, g.stages[0]).empty());
  double smallest = 1e300;
  for (const auto& d : all_profiles(g.users)) smallest = std::min(smallest, brute_force_gap(g.users, g.stages[0], d));
  ASSERT_GT(smallest, 0.0);
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    FipOptions options;
    options.seed = seed;
    options.max_iterations = 1'000'000;  // the repeated profile stops it long before
    const BestResponseDynamicsResult r = run_best_response_dynamics(g.users, g.stages, g.weights, options);
    EXPECT_FALSE(r.trace.converged);
    EXPECT_GT(r.cycle_length, 1) << "seed " << seed;
    EXPECT_LT(r.trace.iterations, 20) << "9 profiles: a repeat within 10 moves";
    EXPECT_GE(r.ne_gap, smallest);
    EXPECT_NEAR(r.ne_gap, brute_force_gap(g.users, g.stages[0], r.demands), 1e-12);
    // The kept profile has the smallest gap of those visited.
    for (double gap : r.trace.ne_gap) EXPECT_LE(r.ne_gap, gap);
    ASSERT_EQ(r.trace.ne_gap.size(), static_cast<std::size_t>(r.trace.iterations));
  }
}

TEST(BestResponseDynamics, TheMoveCapStopsItUnconverged) {
  const TinyGame g = game_without_pure_equilibrium();
  FipOptions options;
  options.max_iterations = 2;  // before any profile can repeat
  const BestResponseDynamicsResult r = run_best_response_dynamics(g.users, g.stages, g.weights, options);
  EXPECT_FALSE(r.trace.converged);
  EXPECT_EQ(r.cycle_length, 0);
  EXPECT_EQ(r.trace.iterations, 2);
  EXPECT_EQ(r.trace.updated_user.size(), 2u);
  EXPECT_GT(r.ne_gap, 0.0);
  EXPECT_NEAR(r.ne_gap, brute_force_gap(g.users, g.stages[0], r.demands), 1e-12);
  EXPECT_EQ(r.kept_last, r.kept_iteration == 3);
}

// The record of the profiles seen (the cycle check) is in the trace's budget: the first chunk
// asked for before the first move counts kSeenProfileBytes per iteration beside the trace, and
// a refusal stops the run before any move.
TEST(BestResponseDynamics, TheRecordOfSeenProfilesIsBudgetedBeforeTheFirstMove) {
  Rng rng(5);
  const TinyGame g = random_game(rng);
  FipOptions options;
  options.max_iterations = std::int64_t{1} << 40;
  const std::int64_t first = fip_trace_first_chunk(g.users.size(), options, true);
  EXPECT_EQ(first, static_cast<std::int64_t>(kFipTraceFirstChunkBytes / (2 * 5 * sizeof(double) + 64)));
  EXPECT_EQ(fip_trace_bytes(g.users.size(), false, first, true),
            static_cast<long double>(first) * (2 * 5 * sizeof(double) + kSeenProfileBytes));
  std::vector<std::pair<std::int64_t, long double>> asked;
  std::int64_t moves = 0;
  options.progress = [&](std::int64_t k, double) { moves = k; };
  options.trace_budget = [&](std::int64_t iterations, long double bytes) {
    asked.emplace_back(iterations, bytes);
    throw Error("max_iterations", "refused");
  };
  EXPECT_THROW(run_best_response_dynamics(g.users, g.stages, g.weights, options), Error);
  ASSERT_EQ(asked.size(), 1u);
  EXPECT_EQ(asked[0].first, first);
  EXPECT_EQ(asked[0].second, fip_trace_bytes(g.users.size(), false, first, true));
  EXPECT_EQ(moves, 0);
}

// What one entry of the record takes: the map's own allocations (nodes and buckets), counted by
// an allocator, plus malloc's 8 bytes of header and its 16-byte rounding per node, stay within
// kSeenProfileBytes per entry at every size up to 10^5 entries.
template <class T>
struct CountingAllocator {
  using value_type = T;
  std::size_t* live;
  explicit CountingAllocator(std::size_t* l) : live(l) {}
  template <class U>
  CountingAllocator(const CountingAllocator<U>& o) : live(o.live) {}
  T* allocate(std::size_t k) {
    // malloc's chunk: the request plus an 8-byte header, rounded up to 16 (at least 32)
    *live += std::max<std::size_t>(32, (k * sizeof(T) + 8 + 15) / 16 * 16);
    return std::allocator<T>().allocate(k);
  }
  void deallocate(T* p, std::size_t k) {
    *live -= std::max<std::size_t>(32, (k * sizeof(T) + 8 + 15) / 16 * 16);
    std::allocator<T>().deallocate(p, k);
  }
  template <class U>
  bool operator==(const CountingAllocator<U>& o) const {
    return live == o.live;
  }
};

TEST(BestResponseDynamics, AnEntryOfTheRecordOfSeenProfilesTakesAtMostItsBudget) {
  std::size_t live = 0, peak_ratio_entries = 0;
  double worst = 0;
  {
    std::unordered_map<std::uint64_t, std::int64_t, std::hash<std::uint64_t>, std::equal_to<>,
                       CountingAllocator<std::pair<const std::uint64_t, std::int64_t>>>
        seen(0, std::hash<std::uint64_t>{}, std::equal_to<>{},
             CountingAllocator<std::pair<const std::uint64_t, std::int64_t>>(&live));
    Rng rng(3);
    for (std::int64_t k = 0; k < 100'000; ++k) {
      seen.emplace(static_cast<std::uint64_t>(rng.uniform_int(0, std::numeric_limits<std::int64_t>::max())), k);
      const double per = static_cast<double>(live) / static_cast<double>(seen.size());
      if (seen.size() >= 64 && per > worst) worst = per, peak_ratio_entries = seen.size();
    }
  }
  EXPECT_LE(worst, static_cast<double>(kSeenProfileBytes)) << "at " << peak_ratio_entries << " entries";
  EXPECT_EQ(live, 0u);
}

}  // namespace
}  // namespace smg
