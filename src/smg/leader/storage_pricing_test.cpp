#include "smg/leader/storage_pricing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <functional>
#include <algorithm>
#include <cstdlib>

#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/packet.hpp"
#include "smg/storage_game/no_regret.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

// Tiny storage games: 2 classes of users with batteries and concave-ish utility tables,
// 2 stages, 2 renewable levels; the path tree is small, so U and NashConv are exact.
Scenario tiny(std::uint64_t seed) {
  testing::TinyGameSpec spec;
  spec.users = 2;
  spec.stages = 2;
  spec.levels = 2;
  spec.bmax = 1;
  spec.dmax = 2;
  spec.cmax = 3;
  return testing::tiny_scenario(seed, spec);
}

StoragePricingOptions pricing_options(double tolerance) {
  StoragePricingOptions o;
  o.learning.variant = FictitiousPlayVariant::Expected;
  o.learning.averaging = FictitiousPlayAveraging::ReachWeighted;
  o.learning.policy_step_exponent = o.learning.belief_step_exponent = 0.8;
  o.learning.iterations = 20'000;
  o.learning.checkpoint_every = 10;
  o.learning.nashconv_tolerance = tolerance;
  return o;
}

// The independent computation: every grid point learned cold (from the uniform start, not
// from a neighbour) to convergence, its U by enumerating every joint outcome of the learned
// profile (testing::brute_force_values), the best point by comparing those.
struct ColdPoint {
  double leader_payoff = 0;
  double nashconv = 0;
};

ColdPoint learn_cold(const Scenario& scenario, double alpha, double beta, double tolerance) {
  Scenario at = scenario;
  at.pricing.alpha = alpha;
  at.pricing.beta = beta;
  const StorageGame game(at);
  FictitiousPlayOptions o = pricing_options(tolerance).learning;  // from the uniform start
  const StorageLearning learned = fictitious_play(game, o);
  return {testing::brute_force_values(at, game, learned.policy).leader, learned.nashconv.back().mean_per_user};
}

class StoragePricingAgainstColdEnumeration : public ::testing::TestWithParam<std::uint64_t> {};

TEST_P(StoragePricingAgainstColdEnumeration, EveryPointAndTheBestPointAgree) {
  const Scenario s = tiny(GetParam());
  const PricingGrid grid{{0.5, 1.0, 1.5}, {0.5, 1.25, 2.0}};
  constexpr double kTolerance = 1e-7;
  const StoragePricingResult warm = search_storage_pricing(s, grid, pricing_options(kTolerance));
  ASSERT_EQ(warm.grid.size(), 9u);
  std::size_t best = 0;
  std::vector<double> cold_u;
  for (std::size_t ia = 0; ia < 3; ++ia)
    for (std::size_t ib = 0; ib < 3; ++ib) {
      const std::size_t k = ia * 3 + ib;
      const StoragePricingPoint& p = warm.grid[k];
      SCOPED_TRACE(::testing::Message() << "alpha " << grid.alpha[ia] << ", beta " << grid.beta[ib]);
      EXPECT_EQ(p.alpha, grid.alpha[ia]);
      EXPECT_EQ(p.beta, grid.beta[ib]);
      EXPECT_TRUE(p.converged);
      EXPECT_LE(p.nashconv_mean, kTolerance);
      EXPECT_TRUE(p.exact);
      EXPECT_TRUE(p.certificate);
      EXPECT_FALSE(p.leader_standard_error);
      const ColdPoint cold = learn_cold(s, grid.alpha[ia], grid.beta[ib], kTolerance);
      EXPECT_LE(cold.nashconv, kTolerance);
      // Two ε-equilibria (ε = 1e-7 per user) of these games: U agrees to 1e-4 (relative).
      EXPECT_NEAR(p.leader_payoff, cold.leader_payoff, 1e-4 * (1 + std::abs(cold.leader_payoff)));
      cold_u.push_back(cold.leader_payoff);
      if (cold.leader_payoff > cold_u[best]) best = k;
    }
  EXPECT_EQ(warm.best_index, best);
  EXPECT_EQ(warm.best.pricing.alpha, grid.alpha[best / 3]);
  EXPECT_EQ(warm.best.pricing.beta, grid.beta[best % 3]);
  // The best point's certificate is its own learned policy's NashConv.
  EXPECT_EQ(warm.best.nashconv(), warm.best_point().nashconv_mean);
  EXPECT_EQ(warm.best.leader_payoff(), warm.best_point().leader_payoff);
}

INSTANTIATE_TEST_SUITE_P(TinyGames, StoragePricingAgainstColdEnumeration, ::testing::Values(3u, 11u, 29u));

TEST(StoragePricing, WarmStartsStartFromTheNeighbourAndColdStartsDoNot) {
  const Scenario s = tiny(5);
  const PricingGrid grid{{0.5, 1.0}, {0.5, 1.0, 1.5}};
  StoragePricingOptions o = pricing_options(1e-5);
  const StoragePricingResult warm = search_storage_pricing(s, grid, o);
  // The tree of neighbours: (0, 0) cold, (1, 0) from (0, 0), (i, j) from (i, j − 1).
  EXPECT_FALSE(warm.grid[0].warm_start_from);
  EXPECT_EQ(warm.grid[3].warm_start_from, 0u);
  EXPECT_EQ(warm.grid[1].warm_start_from, 0u);
  EXPECT_EQ(warm.grid[5].warm_start_from, 4u);
  o.warm_start = false;
  const StoragePricingResult cold = search_storage_pricing(s, grid, o);
  for (const StoragePricingPoint& p : cold.grid) EXPECT_FALSE(p.warm_start_from);
  std::int64_t total = 0;
  for (const StoragePricingPoint& p : warm.grid) total += p.iterations;
  EXPECT_EQ(total, warm.iterations);
}

TEST(StoragePricing, TheIterationCapStopsAPointAndItSaysSo) {
  const Scenario s = tiny(3);
  StoragePricingOptions o = pricing_options(1e-12);
  o.learning.iterations = 20;
  const StoragePricingResult r = search_storage_pricing(s, {{1.0}, {1.0}}, o);
  EXPECT_EQ(r.grid[0].iterations, 20);
  EXPECT_FALSE(r.grid[0].converged);
  EXPECT_GT(r.grid[0].nashconv_mean, 1e-12);
  EXPECT_EQ(r.unconverged(), 1u);
}

TEST(StoragePricing, NeedsATolerance) {
  const Scenario s = tiny(3);
  StoragePricingOptions o = pricing_options(1e-4);
  o.learning.nashconv_tolerance.reset();
  EXPECT_THROW(search_storage_pricing(s, {{1.0}, {1.0}}, o), SettingsError);
  o.learning.nashconv_tolerance = 0;
  EXPECT_THROW(search_storage_pricing(s, {{1.0}, {1.0}}, o), SettingsError);
}


// The leader against the learned CCE (algorithm cce): every point is learned by regret matching
// until the CCE gap of its mixture is at most the tolerance; U is the average policy's.
StoragePricingOptions cce_pricing_options(double tolerance) {
  StoragePricingOptions o = pricing_options(tolerance);
  o.algorithm = StorageAlgorithm::NoRegret;
  o.no_regret.iterations = 20'000;
  o.no_regret.checkpoint_every = 10;
  return o;
}

class StoragePricingAgainstTheLearnedCce : public ::testing::TestWithParam<std::uint64_t> {};

// Cold starts: every point is the run `no_regret_learning` makes alone at its prices for as
// many iterations (the same policy, bit for bit, and the same CCE gap); its U is the enumerated
// U of that policy, and the best point is the one of highest U.
TEST_P(StoragePricingAgainstTheLearnedCce, EveryPointIsTheRunAloneAtItsPrices) {
  const Scenario s = tiny(GetParam());
  const PricingGrid grid{{0.5, 1.0, 1.5}, {0.5, 2.0}};
  constexpr double kTolerance = 1e-3;
  StoragePricingOptions o = cce_pricing_options(kTolerance);
  o.warm_start = false;
  const StoragePricingResult r = search_storage_pricing(s, grid, o);
  ASSERT_EQ(r.grid.size(), 6u);
  std::vector<double> u;
  for (std::size_t k = 0; k < r.grid.size(); ++k) {
    const StoragePricingPoint& p = r.grid[k];
    SCOPED_TRACE(::testing::Message() << "alpha " << p.alpha << ", beta " << p.beta);
    ASSERT_TRUE(p.cce_gap);
    EXPECT_TRUE(p.converged);
    EXPECT_LE(p.cce_gap->mean_per_user, kTolerance);
    EXPECT_EQ(p.cce_gap->method, "history tree (exact)");
    EXPECT_TRUE(p.certificate);
    EXPECT_TRUE(std::isnan(p.nashconv_mean));
    EXPECT_FALSE(p.warm_start_from);
    Scenario at = s;
    at.pricing.alpha = p.alpha;
    at.pricing.beta = p.beta;
    const StorageGame game(at);
    NoRegretOptions alone = o.no_regret;  // no tolerance: exactly the point's iterations
    alone.iterations = p.iterations;
    const StorageLearning learned = no_regret_learning(game, alone);
    EXPECT_EQ(learned.cce_gap.back().mean_per_user, p.cce_gap->mean_per_user);
    const double enumerated = testing::brute_force_values(at, game, learned.policy).leader;
    EXPECT_NEAR(p.leader_payoff, enumerated, 1e-9 * (1 + std::abs(enumerated)));
    u.push_back(p.leader_payoff);
    if (k == r.best_index) {
      EXPECT_EQ(r.best.learning.policy.probability, learned.policy.probability);
      ASSERT_TRUE(r.best.cce_gap());
      EXPECT_EQ(r.best.cce_gap()->mean_per_user, p.cce_gap->mean_per_user);
    }
  }
  for (std::size_t k = 0; k < u.size(); ++k) EXPECT_GE(u[r.best_index], u[k]) << k;
  EXPECT_EQ(r.best.pricing.alpha, grid.alpha[r.best_index / 2]);
  EXPECT_EQ(r.best.pricing.beta, grid.beta[r.best_index % 2]);
}

INSTANTIATE_TEST_SUITE_P(TinyGames, StoragePricingAgainstTheLearnedCce, ::testing::Values(3u, 11u, 29u));

// Warm starts: a point's π⁰ is its neighbour's average policy; every point still reaches the
// tolerance, the best point has the highest U, and a packed point comes back whole.
TEST(StoragePricing, WarmStartedCcePointsReachTheToleranceAndPackWhole) {
  const Scenario s = tiny(5);
  const PricingGrid grid{{0.5, 1.0}, {0.5, 1.0, 1.5}};
  const StoragePricingResult r = search_storage_pricing(s, grid, cce_pricing_options(1e-3));
  EXPECT_EQ(r.grid[5].warm_start_from, 4u);
  for (const StoragePricingPoint& p : r.grid) {
    ASSERT_TRUE(p.cce_gap);
    EXPECT_TRUE(p.converged);
    EXPECT_LE(p.cce_gap->mean_per_user, 1e-3);
    EXPECT_LE(p.leader_payoff, r.best_point().leader_payoff);
  }
  EXPECT_EQ(r.unconverged(), 0u);
  PacketWriter out;
  pack(out, r.grid[4]);
  PacketReader in(out.bytes());
  StoragePricingPoint back;
  unpack(in, back);
  EXPECT_TRUE(in.done());
  ASSERT_TRUE(back.cce_gap);
  EXPECT_EQ(back.cce_gap->mean_per_user, r.grid[4].cce_gap->mean_per_user);
  EXPECT_EQ(back.cce_gap->max_per_user, r.grid[4].cce_gap->max_per_user);
  EXPECT_EQ(back.cce_gap->method, r.grid[4].cce_gap->method);
  EXPECT_EQ(back.cce_gap->iteration, r.grid[4].cce_gap->iteration);
  EXPECT_EQ(back.iterations, r.grid[4].iterations);
  EXPECT_EQ(back.leader_payoff, r.grid[4].leader_payoff);
}

void expect_same_search(const StoragePricingResult& a, const StoragePricingResult& b) {
  ASSERT_EQ(a.grid.size(), b.grid.size());
  for (std::size_t k = 0; k < a.grid.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(a.grid[k].alpha, b.grid[k].alpha);
    EXPECT_EQ(a.grid[k].beta, b.grid[k].beta);
    EXPECT_EQ(a.grid[k].leader_payoff, b.grid[k].leader_payoff);
    EXPECT_EQ(a.grid[k].nashconv_mean, b.grid[k].nashconv_mean);
    EXPECT_EQ(a.grid[k].nashconv_sum, b.grid[k].nashconv_sum);
    EXPECT_EQ(a.grid[k].nashconv_method, b.grid[k].nashconv_method);
    EXPECT_EQ(a.grid[k].iterations, b.grid[k].iterations);
    EXPECT_EQ(a.grid[k].converged, b.grid[k].converged);
    EXPECT_EQ(a.grid[k].warm_start_from, b.grid[k].warm_start_from);
    EXPECT_EQ(a.grid[k].evaluation, b.grid[k].evaluation);
  }
  EXPECT_EQ(a.best_index, b.best_index);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.best.pricing.alpha, b.best.pricing.alpha);
  EXPECT_EQ(a.best.pricing.beta, b.best.pricing.beta);
  EXPECT_EQ(a.best.learning.policy.probability, b.best.learning.policy.probability);
  EXPECT_EQ(a.best.learning.beliefs, b.best.learning.beliefs);
  EXPECT_EQ(a.best.evaluation.leader_payoff, b.best.evaluation.leader_payoff);
  EXPECT_EQ(a.best.evaluation.values, b.best.evaluation.values);
}

// A search stopped after any step and resumed from its journal's state ends as the search
// never stopped: the same points, best point, equilibrium and iterations (warm and cold).
TEST(StoragePricing, AResumedSearchEndsAsOneNeverStopped) {
  const Scenario s = tiny(5);
  const PricingGrid grid{{0.5, 1.0, 1.5}, {0.5, 1.0, 1.5}};
  for (bool warm : {true, false}) {
    SCOPED_TRACE(warm);
    StoragePricingOptions o = pricing_options(1e-5);
    o.warm_start = warm;
    std::vector<std::vector<std::byte>> states;
    std::vector<std::size_t> done;
    StoragePricingJournal journal;
    journal.save = [&](std::span<const std::byte> state, std::size_t points_done, std::size_t points) {
      EXPECT_EQ(points, 9u);
      states.emplace_back(state.begin(), state.end());
      done.push_back(points_done);
    };
    const StoragePricingResult whole = search_storage_pricing(s, grid, o, {}, journal);
    // Saving takes microseconds here, each point milliseconds: every step but the last is saved.
    ASSERT_GE(states.size(), 1u);
    for (std::size_t k = 1; k < done.size(); ++k) EXPECT_LT(done[k - 1], done[k]);
    EXPECT_LT(done.back(), 9u);
    for (std::size_t k = 0; k < states.size(); ++k) {
      SCOPED_TRACE(done[k]);
      StoragePricingJournal from;
      from.resume = states[k];
      std::size_t saved_after = 0;
      from.save = [&](std::span<const std::byte>, std::size_t points_done, std::size_t) {
        EXPECT_GT(points_done, done[k]);  // only the steps after the resumed one run
        ++saved_after;
      };
      expect_same_search(search_storage_pricing(s, grid, o, {}, from), whole);
    }
  }
}

// A journal of another grid or other options is refused, naming `resume`, before any point.
TEST(StoragePricing, AJournalOfAnotherSearchIsRefused) {
  const Scenario s = tiny(5);
  const PricingGrid grid{{0.5, 1.0}, {0.5, 1.0}};
  StoragePricingOptions o = pricing_options(1e-5);
  StoragePricingJournal journal;
  journal.save = [&](std::span<const std::byte> state, std::size_t, std::size_t) {
    if (journal.resume.empty()) journal.resume.assign(state.begin(), state.end());
  };
  search_storage_pricing(s, grid, o, {}, journal);
  ASSERT_FALSE(journal.resume.empty());
  journal.save = {};
  const auto refused = [&](const PricingGrid& g, const StoragePricingOptions& options) {
    try {
      search_storage_pricing(s, g, options, {}, journal);
    } catch (const Error& e) {
      return e.key() == "resume";
    }
    return false;
  };
  EXPECT_TRUE(refused({{0.5, 1.1}, {0.5, 1.0}}, o));
  StoragePricingOptions cold = o;
  cold.warm_start = false;
  EXPECT_TRUE(refused(grid, cold));
  StoragePricingOptions shorter = o;
  shorter.learning.iterations = 100;
  EXPECT_TRUE(refused(grid, shorter));
  journal.resume.resize(journal.resume.size() / 2);
  EXPECT_TRUE(refused(grid, o));  // cut short: damaged
  journal.resume.assign(16, std::byte{0});
  EXPECT_TRUE(refused(grid, o));
}

// The search keeps every α row's latest equilibrium and the best one, and its journal packs them
// all again: a grid whose rows would not fit is refused before its first point, naming the
// grid's α, and the journal counts. Here the rows fill three quarters of the budget: the
// search starts alone (its first point is reported), and is refused with a journal.
TEST(StoragePricing, RowEquilibriaThatDoNotFitAreRefusedBeforeTheFirstPoint) {
  const Scenario s = tiny(5);
  setenv("SMG_MEMORY_LIMIT_MB", "2", 1);
  const auto budget = static_cast<double>(memory_budget().bytes);
  const StorageGame game(s);
  const double equilibrium =
      static_cast<double>(game.probabilities() + game.classes() * static_cast<std::size_t>(game.stages() * game.levels())) *
      sizeof(double);
  const auto rows = static_cast<std::size_t>(0.75 * budget / equilibrium) - 1;
  PricingGrid grid{std::vector<double>(rows), {1.0}};
  for (std::size_t i = 0; i < rows; ++i) grid.alpha[i] = 0.5 + static_cast<double>(i) * 1e-3;
  struct Started {};
  const StoragePricingProgress stop_at_first = [](std::size_t, std::size_t, const StoragePricingPoint&) {
    throw Started{};
  };
  EXPECT_THROW(search_storage_pricing(s, grid, pricing_options(1e-3), stop_at_first), Started);
  StoragePricingJournal journal;
  journal.save = [](std::span<const std::byte>, std::size_t, std::size_t) {};
  try {
    search_storage_pricing(s, grid, pricing_options(1e-3), stop_at_first, journal);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.key(), "pricing.grid.alpha") << e.what();
    EXPECT_NE(std::string(e.what()).find("(and their journal)"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("fewer α values"), std::string::npos) << e.what();
  }
  unsetenv("SMG_MEMORY_LIMIT_MB");
}

// The constraints on the storage game's search (issue 21 §2 on G1), against an independent
// computation: every point of a cold 3 × 3 grid learned alone, its revenue and each group's bill
// by enumerating every joint outcome of its learned policy (testing::brute_force_values). With
// revenue at most the grid's median, the answer is the best point whose enumerated revenue
// stays below it; bills no higher than at the first point (bill_increase_max = 0 against
// them); and when no point can hold, the search says which comes nearest.
TEST(StoragePricing, ConstraintsKeepTheBestFeasiblePointAsEnumerationFindsIt) {
  const Scenario s = tiny(5);
  const PricingGrid grid{{0.5, 1.0, 1.5}, {0.5, 1.0, 1.5}};
  StoragePricingOptions o = pricing_options(1e-5);
  o.warm_start = false;
  struct Enumerated {
    double leader = 0, revenue = 0;
    std::vector<double> group_bills;
  };
  std::vector<Enumerated> points;
  for (double alpha : grid.alpha)
    for (double beta : grid.beta) {
      Scenario at = s;
      at.pricing.alpha = alpha, at.pricing.beta = beta;
      const StorageEquilibrium eq = solve_storage_equilibrium(s, at.pricing, o);
      const testing::BruteForceValues bf = testing::brute_force_values(at, StorageGame(at), eq.learning.policy);
      Enumerated e{bf.leader, bf.revenue, {}};
      const Population& users = s.users;
      for (std::size_t g = 0; g < users.group_first.size(); ++g) {
        const std::size_t last = g + 1 < users.group_first.size() ? users.group_first[g + 1] : users.size();
        double total = 0;
        for (std::size_t i = users.group_first[g]; i < last; ++i) total += bf.bills[i];
        e.group_bills.push_back(total / static_cast<double>(last - users.group_first[g]));
      }
      points.push_back(std::move(e));
    }
  std::vector<double> revenues;
  for (const Enumerated& e : points) revenues.push_back(e.revenue);
  std::sort(revenues.begin(), revenues.end());
  const double cap = revenues[4];
  const auto best_below = [&](const std::function<bool(const Enumerated&)>& holds) {
    std::optional<std::size_t> best;
    for (std::size_t k = 0; k < points.size(); ++k)
      if (holds(points[k]) && (!best || points[k].leader > points[*best].leader)) best = k;
    return best;
  };
  const auto tolerance = [](double limit) { return 1e-7 * std::max(1.0, std::abs(limit)); };

  StoragePricingOptions capped = o;
  capped.constraints.revenue_max = cap;
  const StoragePricingResult r = search_storage_pricing(s, grid, capped);
  const std::optional<std::size_t> expected =
      best_below([&](const Enumerated& e) { return e.revenue <= cap + tolerance(cap); });
  ASSERT_TRUE(expected);
  EXPECT_EQ(r.best_index, *expected);
  for (std::size_t k = 0; k < points.size(); ++k) {
    SCOPED_TRACE(k);
    ASSERT_EQ(r.grid[k].checks.size(), 1u);
    EXPECT_NEAR(r.grid[k].checks[0].value, points[k].revenue, tolerance(points[k].revenue));
    if (std::abs(points[k].revenue - cap) > tolerance(cap)) EXPECT_EQ(*r.grid[k].feasible, points[k].revenue < cap);
  }
  const std::size_t all_best = *best_below([](const Enumerated&) { return true; });
  ASSERT_TRUE(r.unconstrained_best_index);
  EXPECT_EQ(*r.unconstrained_best_index, all_best);
  EXPECT_EQ(r.binding, all_best == *expected ? std::vector<std::string>{} : std::vector<std::string>{"revenue_max"});

  StoragePricingOptions billed = o;
  billed.constraints.bill_increase_max = 0;
  for (std::size_t g = 0; g < points[0].group_bills.size(); ++g)
    billed.flat_bills.push_back({s.users.group_keys[g], 1, points[0].group_bills[g]});
  const StoragePricingResult b = search_storage_pricing(s, grid, billed);
  const auto no_dearer = [&](const Enumerated& e) {
    for (std::size_t g = 0; g < e.group_bills.size(); ++g)
      if (e.group_bills[g] > points[0].group_bills[g] + tolerance(points[0].group_bills[g])) return false;
    return true;
  };
  EXPECT_EQ(b.best_index, *best_below(no_dearer));
  for (std::size_t k = 0; k < points.size(); ++k)
    for (std::size_t g = 0; g < points[k].group_bills.size(); ++g)
      EXPECT_NEAR(b.grid[k].checks[g].value, points[k].group_bills[g], tolerance(points[k].group_bills[g]));

  StoragePricingOptions impossible = o;
  impossible.constraints.revenue_max = revenues.front() / 2 - 1;
  try {
    search_storage_pricing(s, grid, impossible);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.key(), "constraints");
    EXPECT_NE(std::string(e.what()).find("no point of the 3 × 3 grid satisfies them"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("revenue_max is"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace smg
