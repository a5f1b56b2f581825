#include "smg/leader/time_of_use_pricing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/flat_tariff.hpp"
#include "smg/leader/leader_payoff.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

/// A tiny G2 scenario: two groups (θ lists with D = {0..dmax} and D = {1..dmax + 1}), stages of
/// forecast `forecast`, levels ±0.5, the leader's target `target`.
Scenario tiny(const std::vector<double>& theta, const std::vector<double>& theta2, int dmax,
              const std::vector<double>& forecast, double target = 2) {
  std::string f = "[", th = "[", th2 = "[";
  for (double x : forecast) f += fmt::format("{}, ", x);
  for (double x : theta) th += fmt::format("{}, ", x);
  for (double x : theta2) th2 += fmt::format("{}, ", x);
  std::string text = fmt::format(
      "[renewables]\nforecast = {}]\nlevels = [0.5, -0.5]\ntransition = [[0.6, 0.4], [0.3, 0.7]]\ninitial = [0.5, "
      "0.5]\n[pricing]\nalpha = 1\nbeta = 1\ngamma1 = 0.5\ngamma2 = 0.5\n[leader]\nunit_cost = 1\npenalty = 0.1\ntarget = {}\n[[users]]\ntheta = "
      "{}]\ndmax = {}\n",
      f, target, th, dmax);
  if (!theta2.empty()) text += fmt::format("[[users]]\ntheta = {}]\ndmin = 1\ndmax = {}\n", th2, dmax + 1);
  return parse_scenario(text, "tiny");
}

/// U of the time-of-use rule with `prices` on `blocks`, by the demand-game solver.
double payoff_at(const Scenario& s, std::vector<TariffBlock> blocks, const std::vector<double>& prices) {
  PricingRule r;
  r.family = PriceRuleFamily::TimeOfUse;
  for (std::size_t j = 0; j < blocks.size(); ++j) blocks[j].price = prices[j];
  r.blocks = blocks;
  DemandGameOptions totals;
  totals.profiles = false;
  return expected_leader_payoff(*s.leader, DemandGameSolver(s).solve(r, totals).outcomes);
}

/// The prices a brute force tries in [0, top]: a fine grid, every θ and just below every θ.
std::vector<double> trial_prices(const Scenario& s, double top, int m) {
  std::vector<double> p;
  for (int i = 0; i <= m; ++i) p.push_back(top * i / m);
  for (double th : s.users.theta) {
    p.push_back(th);
    p.push_back(th - 1e-7);
  }
  return p;
}

TEST(TimeOfUsePricing, ParsesBlocksAndNamesTheKeyOnBadOnes) {
  const std::vector<TariffBlock> b = parse_tariff_blocks("1-7, 8-17,18-24", 24, "compare_blocks");
  ASSERT_EQ(b.size(), 3u);
  EXPECT_EQ(b[1].first_stage, 8);
  EXPECT_EQ(b[1].last_stage, 17);
  EXPECT_EQ(tariff_blocks_text(parse_tariff_blocks("1,2-3", 3, "k")), "1,2-3");
  for (const char* bad : {"1-7,9-24", "1-8,8-24", "1-7,8-25", "0-7,8-24", "1-7,8-17", "7-1", "1-x", "", "1-7,,8-24",
                          "2-24", "1.5-24"}) {
    try {
      parse_tariff_blocks(bad, 24, "compare_blocks");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const SettingsError& e) {
      EXPECT_NE(std::string(e.what()).find("compare_blocks"), std::string::npos) << e.what();
    }
  }
}

TEST(TimeOfUsePricing, DefaultBlocksCutTheHorizonInThree) {
  EXPECT_EQ(tariff_blocks_text(default_tariff_blocks(24)), "1-8,9-16,17-24");
  EXPECT_EQ(tariff_blocks_text(default_tariff_blocks(7)), "1-2,3-4,5-7");
  EXPECT_EQ(tariff_blocks_text(default_tariff_blocks(2)), "1,2");
  EXPECT_EQ(tariff_blocks_text(default_tariff_blocks(1)), "1");
}

TEST(TimeOfUsePricing, EqualsABruteForceOverPricesAndBreakpointsOnTinyInstances) {
  std::mt19937_64 rng(20261225);
  std::uniform_real_distribution<double> theta(0.5, 3.0);
  for (int trial = 0; trial < 12; ++trial) {
    const int n = 2 + trial % 4;  // 2..5 users
    std::vector<double> th, th2;
    for (int i = 0; i < n; ++i) (i % 2 ? th2 : th).push_back(std::round(theta(rng) * 100) / 100);
    if (th.empty()) std::swap(th, th2);
    const int T = 1 + trial % 3;
    std::vector<double> forecast;
    for (int t = 0; t < T; ++t) forecast.push_back(1 + t);
    const Scenario s = tiny(th, th2, 2, forecast, 1 + trial % 3);
    const std::vector<TariffBlock> blocks = default_tariff_blocks(T);  // 1..3 blocks
    const TimeOfUsePricingResult x = search_time_of_use_pricing(s, blocks, {}, "compare_blocks");
    ASSERT_EQ(x.blocks.size(), blocks.size());
    const double top = *std::max_element(s.users.theta.begin(), s.users.theta.end());
    EXPECT_DOUBLE_EQ(x.price_high, top);
    // Per block, the others at the answer: no trial price beats the block's supremum, and the
    // best trial (a price just below a breakpoint) comes within its step of it.
    std::vector<double> prices;
    for (const auto& b : x.blocks) prices.push_back(b.block.price);
    double brute_total = 0;
    for (std::size_t j = 0; j < blocks.size(); ++j) {
      double best = -std::numeric_limits<double>::infinity();
      const double others = x.leader_payoff - x.blocks[j].leader_payoff;
      for (double p : trial_prices(s, top, 400)) {
        std::vector<double> q = prices;
        q[j] = p;
        const double u = payoff_at(s, blocks, q);
        EXPECT_LE(u, x.supremum + 1e-9) << "trial " << trial << " block " << j << " price " << p;
        best = std::max(best, u - others);
      }
      EXPECT_NEAR(best, x.blocks[j].supremum, 1e-5) << "trial " << trial << " block " << j;
      brute_total += best;
    }
    EXPECT_NEAR(brute_total, x.supremum, 1e-5 * blocks.size());
    // The reported point: within 1e-9·max(1, |sup|) of the supremum, never above it.
    EXPECT_LE(x.leader_payoff, x.supremum + 1e-12 * std::max(1.0, std::abs(x.supremum)));
    EXPECT_GE(x.leader_payoff, x.supremum - 1e-9 * std::max(1.0, std::abs(x.supremum)));
    EXPECT_NEAR(payoff_at(s, blocks, prices), x.leader_payoff, 1e-12);
    if (x.attained) {
      EXPECT_NEAR(x.leader_payoff, x.supremum, 1e-12);
    }
  }
}

TEST(TimeOfUsePricing, OneBlockIsTheBestFlatTariff) {
  const Scenario s = tiny({1.2, 1.7, 2.5}, {1.4, 3.1}, 3, {2, 5, 1}, 4);
  const TimeOfUsePricingResult x = search_time_of_use_pricing(s, {{1, 3, 0}}, {}, "compare_blocks");
  double best = -std::numeric_limits<double>::infinity();
  for (double p : trial_prices(s, 3.1, 2000)) {
    if (!(p > 0)) continue;
    const double u = expected_leader_payoff(*s.leader, flat_tariff_response(s, p).outcomes);
    EXPECT_LE(u, x.supremum + 1e-9) << p;
    best = std::max(best, u);
  }
  EXPECT_NEAR(best, x.supremum, 1e-5);
  // The sup lies just below a θ (U rises with p up to it): not attained, the point just below.
  EXPECT_FALSE(x.attained);
  const double p = x.blocks[0].block.price;
  EXPECT_NEAR(expected_leader_payoff(*s.leader, flat_tariff_response(s, p).outcomes), x.leader_payoff, 1e-12);
  EXPECT_TRUE(std::any_of(s.users.theta.begin(), s.users.theta.end(),
                          [&](double th) { return p < th && th - p < 1e-6; }));
}

TEST(TimeOfUsePricing, TwoBlocksSeparateAsAJointBruteForceShows) {
  const Scenario s = tiny({0.8, 1.6, 2.2}, {1.1}, 2, {1, 4, 2, 3}, 3);
  const std::vector<TariffBlock> blocks = parse_tariff_blocks("1-2,3-4", 4, "compare_blocks");
  const TimeOfUsePricingResult x = search_time_of_use_pricing(s, blocks, {}, "compare_blocks");
  const std::vector<double> trials = trial_prices(s, 2.2, 60);
  double joint = -std::numeric_limits<double>::infinity();
  for (double p1 : trials)
    for (double p2 : trials) joint = std::max(joint, payoff_at(s, blocks, {p1, p2}));
  EXPECT_NEAR(joint, x.supremum, 1e-5);
  EXPECT_LE(joint, x.supremum + 1e-12);
  EXPECT_NEAR(x.blocks[0].supremum + x.blocks[1].supremum, x.supremum, 1e-12);
}

TEST(TimeOfUsePricing, RefusesBlocksThatMissTheScenariosStages) {
  const Scenario s = tiny({1.0, 2.0}, {}, 1, {1, 2});
  EXPECT_THROW(search_time_of_use_pricing(s, {{1, 1, 0}}, {}, "compare_blocks"), SettingsError);
  EXPECT_THROW(search_time_of_use_pricing(s, {{1, 1, 0}, {2, 3, 0}}, {}, "compare_blocks"), SettingsError);
}

}  // namespace
}  // namespace smg
