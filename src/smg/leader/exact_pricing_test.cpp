#include "smg/leader/exact_pricing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <tuple>

#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/leader_payoff.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

/// A tiny G2 scenario: `theta` users with D = {0..dmax}, stages of forecast `forecast`, levels ±0.5.
Scenario tiny(const std::vector<double>& theta, int dmax, const std::vector<double>& forecast,
              const std::string& pricing = "alpha = 1\nbeta = 1\ngamma1 = 0.5\ngamma2 = 0.5\n",
              const std::string& initial = "[0.5, 0.5]") {
  std::string f = "[";
  for (double x : forecast) f += fmt::format("{}, ", x);
  std::string th = "[";
  for (double x : theta) th += fmt::format("{}, ", x);
  const std::string text = fmt::format(
      "[renewables]\nforecast = {}]\nlevels = [0.5, -0.5]\ntransition = [[0.6, 0.4], [0.3, 0.7]]\ninitial = {}\n"
      "[pricing]\n{}[leader]\nunit_cost = 1\npenalty = 0.1\ntarget = 2\n[[users]]\ntheta = {}]\ndmax = {}\n",
      f, initial, pricing, th, dmax);
  return parse_scenario(text, "tiny");
}

/// U at (α, β) (study) by the demand-game solver, totals only.
double payoff_at(const Scenario& s, const DemandGameSolver& solver, PricingRule rule) {
  DemandGameOptions totals;
  totals.profiles = false;
  return expected_leader_payoff(*s.leader, solver.solve(rule, totals).outcomes);
}

/// The best U over an m × m grid of the box (study rule).
double grid_best(const Scenario& s, const DemandGameSolver& solver, const ExactPricingOptions& o, int m) {
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      PricingRule r = s.pricing;
      r.alpha = o.alpha_low + (o.alpha_high - o.alpha_low) * i / (m - 1);
      r.beta = o.beta_low + (o.beta_high - o.beta_low) * j / (m - 1);
      best = std::max(best, payoff_at(s, solver, r));
    }
  return best;
}

ExactPricingOptions box(double a1, double a2, double b1, double b2) {
  ExactPricingOptions o;
  o.alpha_low = a1;
  o.alpha_high = a2;
  o.beta_low = b1;
  o.beta_high = b2;
  return o;
}

// Random tiny instances (2–4 users, 1–2 stages, 2 levels, ranges of 2–4 units): the exact
// supremum is ≥ every point of a 401 × 401 grid and close to the grid's best; the returned
// point's U (re-solved) is within the tolerance of the supremum and ≥ the grid's best.
TEST(ExactPricing, SupremumBoundsAFineGridAndTheBestPointIsWithinTheTolerance) {
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> theta(1.5, 3.5);
  for (int instance = 0; instance < 3; ++instance) {
    std::vector<double> th(2 + instance);
    for (double& x : th) x = std::round(theta(rng) * 100) / 100;
    const std::vector<double> forecast = instance == 1 ? std::vector<double>{1.5} : std::vector<double>{1, 2};
    const Scenario s = tiny(th, 2 + instance, forecast);
    const DemandGameSolver solver(s);
    const ExactPricingOptions o = box(0.5, 4, 0.5, 4);
    const ExactPricingResult r = search_exact_pricing(s, solver, o);
    const double grid = grid_best(s, solver, o, 401);
    const double scale = std::max(1.0, std::abs(grid));
    SCOPED_TRACE(fmt::format("instance {}: sup {}, U {}, grid {}", instance, r.supremum, r.leader_payoff, grid));
    EXPECT_TRUE(r.converged);
    EXPECT_GE(r.supremum, grid - 1e-12 * scale);
    EXPECT_LE(r.supremum - grid, 1e-2 * scale);
    EXPECT_GE(r.leader_payoff, grid - 1e-9 * scale);
    EXPECT_GE(r.leader_payoff, r.supremum - 1e-9 * std::max(1.0, std::abs(r.leader_payoff)) - 1e-12 * scale);
    EXPECT_EQ(r.leader_payoff, payoff_at(s, solver, r.best));
    EXPECT_EQ(r.best.family, PriceRuleFamily::Study);
    EXPECT_GE(r.best.alpha, 0.5);
    EXPECT_LE(r.best.alpha, 4);
    EXPECT_GE(r.best.beta, 0.5);
    EXPECT_LE(r.best.beta, 4);
    ASSERT_TRUE(r.best_solution.ne_gap);
    EXPECT_EQ(*r.best_solution.ne_gap, 0);
    EXPECT_GT(r.boxes, 1);
  }
}

// One user (θ = 3, D = {0, 1, 2}), one stage game reached (e = 1.5, γ = 0.5: a = α/2, b = β/2).
// Its second unit is taken iff θ − 2a > b + a, i.e. 3α + β < 6, where U = 2α + β + const is
// largest at the corner (2/3, 4) of that region with the box's top edge β = 4 — which the
// region does not contain (at 3α + β = 6 the unit is not taken): the supremum
// 16/3 − C·(2 − e) − ½k·(2 − e − r0)² is not attained; the point returned lies left of
// α = 2/3 within the tolerance.
TEST(ExactPricing, ASupremumOnAnOpenRegionBoundaryIsReportedNotAttained) {
  const Scenario s = tiny({3}, 2, {1}, "alpha = 1\nbeta = 1\ngamma1 = 0.5\ngamma2 = 0.5\n", "[1, 0]");
  const DemandGameSolver solver(s);
  const ExactPricingOptions o = box(0.5, 1.5, 1, 4);
  const ExactPricingResult r = search_exact_pricing(s, solver, o);
  const double e = 1.5, sup = 16.0 / 3 - (2 - e) - 0.05 * (2 - e - 2) * (2 - e - 2);
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(r.attained);
  EXPECT_NEAR(r.supremum, sup, 1e-8);
  EXPECT_GE(r.supremum, sup - 1e-12);
  EXPECT_LT(r.leader_payoff, sup);
  EXPECT_GE(r.leader_payoff, sup - 1e-9 * sup - 1e-12);
  EXPECT_LT(r.best.alpha, 2.0 / 3);
  EXPECT_NEAR(r.best.alpha, 2.0 / 3, 1e-8);
  EXPECT_EQ(r.best.beta, 4);
  EXPECT_EQ(r.best_solution.outcomes[0].total_demand, 2);
  EXPECT_GE(r.supremum, grid_best(s, solver, o, 401));
  // Inside the region (3α + β ≤ 3.8 < 6) U is linear increasing: one exact box, attained at (0.6, 2).
  const ExactPricingResult inside = search_exact_pricing(s, solver, box(0.5, 0.6, 1, 2));
  EXPECT_TRUE(inside.attained);
  EXPECT_EQ(inside.boxes, 1);
  EXPECT_EQ(inside.best.alpha, 0.6);
  EXPECT_EQ(inside.best.beta, 2);
  EXPECT_EQ(inside.supremum, inside.leader_payoff);
}

// Per-stage rule on 2 stages: the joint brute force over the product of the stages' grids
// (21^4 points) equals the sum of each stage's own best (the separation), and the exact
// per-stage optimum is ≥ it and close to the sum of each stage's 401 × 401 grid best.
TEST(ExactPricing, PerStageSeparationEqualsTheJointOptimum) {
  const std::string per_stage = "rule = \"per-stage\"\nalpha = [1, 1]\nbeta = [1, 1]\ngamma1 = 0.5\ngamma2 = 0.5\n";
  const Scenario s = tiny({2.1, 2.9, 3.3}, 3, {1, 2}, per_stage);
  const DemandGameSolver solver(s);
  const ExactPricingOptions o = box(0.5, 4, 0.5, 4);
  const ExactPricingResult r = search_exact_pricing(s, solver, o);
  ASSERT_EQ(r.problems.size(), 2u);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.best.family, PriceRuleFamily::PerStage);
  ASSERT_EQ(r.best.stage_alpha.size(), 2u);
  EXPECT_EQ(r.leader_payoff, payoff_at(s, solver, r.best));

  auto axis = [&](double lo, double hi, int m, int i) { return lo + (hi - lo) * i / (m - 1); };
  const int m = 21;
  double joint = -std::numeric_limits<double>::infinity();
  PricingRule rule = s.pricing;
  for (int a0 = 0; a0 < m; ++a0)
    for (int b0 = 0; b0 < m; ++b0)
      for (int a1 = 0; a1 < m; ++a1)
        for (int b1 = 0; b1 < m; ++b1) {
          rule.stage_alpha = {axis(0.5, 4, m, a0), axis(0.5, 4, m, a1)};
          rule.stage_beta = {axis(0.5, 4, m, b0), axis(0.5, 4, m, b1)};
          joint = std::max(joint, payoff_at(s, solver, rule));
        }
  // Each stage's own best on the grid (the other stage fixed at (0.5, 0.5)), minus that fixed part.
  auto stage_best = [&](int t, int points, double& fixed_part) {
    double best = -std::numeric_limits<double>::infinity();
    PricingRule q = s.pricing;
    q.stage_alpha = {0.5, 0.5};
    q.stage_beta = {0.5, 0.5};
    DemandGameOptions totals;
    totals.profiles = false;
    const DemandGameSolution base = solver.solve(q, totals);
    fixed_part = 0;
    for (const StageOutcome& oc : base.outcomes)
      if (oc.t != t) fixed_part += oc.probability * stage_leader_payoff(*s.leader, oc.price, oc.total_demand, oc.e);
    for (int i = 0; i < points; ++i)
      for (int j = 0; j < points; ++j) {
        q.stage_alpha[t] = axis(0.5, 4, points, i);
        q.stage_beta[t] = axis(0.5, 4, points, j);
        best = std::max(best, payoff_at(s, solver, q) - fixed_part);
      }
    return best;
  };
  double fixed = 0;
  const double coarse = stage_best(0, m, fixed) + stage_best(1, m, fixed);
  EXPECT_NEAR(joint, coarse, 1e-9 * std::max(1.0, std::abs(joint)));
  const double fine = stage_best(0, 401, fixed) + stage_best(1, 401, fixed);
  const double scale = std::max(1.0, std::abs(fine));
  EXPECT_GE(r.supremum, joint - 1e-12 * scale);
  EXPECT_GE(r.supremum, fine - 1e-12 * scale);
  EXPECT_LE(r.supremum - fine, 1e-2 * scale);
  EXPECT_GE(r.leader_payoff, fine - 2e-9 * scale);
  // Each stage's problem is its stage's part: their values add up to U.
  EXPECT_NEAR(r.problems[0].leader_payoff + r.problems[1].leader_payoff, r.leader_payoff, 1e-9 * scale);
}

TEST(ExactPricing, BadOptionsNameTheirKey) {
  const Scenario s = tiny({2, 3}, 2, {1});
  const DemandGameSolver solver(s);
  auto message = [&](const ExactPricingOptions& o) {
    try {
      search_exact_pricing(s, solver, o);
    } catch (const SettingsError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(box(2, 1, 1, 2)).find("exact_alpha_bounds"), std::string::npos);
  EXPECT_NE(message(box(2, 1, 1, 2)).find("inverted"), std::string::npos);
  EXPECT_NE(message(box(1, 2, 0, 2)).find("exact_beta_bounds"), std::string::npos);
  ExactPricingOptions o = box(1, 2, 1, 2);
  o.max_boxes = 0;
  EXPECT_NE(message(o).find("exact_max_boxes"), std::string::npos);
  o.max_boxes = 10;
  o.tolerance = 0;
  EXPECT_NE(message(o).find("exact_tolerance"), std::string::npos);
}

// A budget of a few boxes stops the search with its certified bounds, not a hang.
TEST(ExactPricing, ASpentBoxBudgetIsReportedWithItsBounds) {
  const Scenario s = tiny({2.1, 2.9, 3.3}, 3, {1, 2});
  const DemandGameSolver solver(s);
  ExactPricingOptions o = box(0.5, 4, 0.5, 4);
  o.max_boxes = 3;
  const ExactPricingResult r = search_exact_pricing(s, solver, o);
  EXPECT_FALSE(r.converged);
  EXPECT_LE(r.boxes, 4);
  EXPECT_GE(r.supremum, r.leader_payoff);
  const ExactPricingResult full = search_exact_pricing(s, solver, box(0.5, 4, 0.5, 4));
  EXPECT_GE(r.supremum, full.leader_payoff);
}

/// Revenue, the largest reachable price and the peak max_t E[D^t] at a rule, from its outcomes
/// (computed here, not by check_constraints).
struct Measured {
  double revenue = 0, top_price = 0, peak = 0;
};
Measured measure(const Scenario& s, const DemandGameSolver& solver, const PricingRule& rule) {
  DemandGameOptions totals;
  totals.profiles = false;
  Measured m;
  std::vector<double> per_stage(static_cast<std::size_t>(s.chain.stages()), 0.0);
  for (const StageOutcome& o : solver.solve(rule, totals).outcomes) {
    m.revenue += o.probability * o.price * o.total_demand;
    if (o.probability > 0) m.top_price = std::max(m.top_price, o.price);
    per_stage[static_cast<std::size_t>(o.t)] += o.probability * o.total_demand;
  }
  m.peak = *std::max_element(per_stage.begin(), per_stage.end());
  return m;
}

bool satisfies(const TariffConstraints& c, const Measured& m, double slack = 1e-9) {
  auto within = [&](double limit) { return slack * std::max(1.0, std::abs(limit)); };
  return (!c.revenue_max || m.revenue <= *c.revenue_max + within(*c.revenue_max)) &&
         (!c.revenue_min || m.revenue >= *c.revenue_min - within(*c.revenue_min)) &&
         (!c.price_cap || m.top_price <= *c.price_cap + within(*c.price_cap)) &&
         (!c.peak_cap || m.peak <= *c.peak_cap + within(*c.peak_cap));
}

// One user (θ = 3, D = {0, 1, 2}), one stage game (e = 1.5: a = α/2, b = β/2) and a box inside
// the region where both units are taken: revenue (a·2 + b)·2 = 2α + β and U = 2α + β + const.
// revenue_max = 2.5 cuts the box along 2α + β = 2.5, where the constrained optimum U = 2.5 +
// const is attained; the price α + β/2 capped at 1.2 gives 2.4 + const. Both bind: the
// unconstrained optimum (0.6, 2) brings 3.2.
TEST(ExactPricing, ABindingRevenueOrPriceCapIsMetOnItsLineAndNamed) {
  const Scenario s = tiny({3}, 2, {1}, "alpha = 1\nbeta = 1\ngamma1 = 0.5\ngamma2 = 0.5\n", "[1, 0]");
  const DemandGameSolver solver(s);
  const double cost = -(2 - 1.5) - 0.05 * (2 - 1.5 - 2) * (2 - 1.5 - 2);  // U − revenue with D = 2
  for (const auto& [field, limit, optimum] : {std::tuple{"revenue_max", 2.5, 2.5}, std::tuple{"price_cap", 1.2, 2.4}}) {
    SCOPED_TRACE(field);
    ExactPricingOptions o = box(0.5, 0.6, 1, 2);
    (std::string(field) == "revenue_max" ? o.constraints.revenue_max : o.constraints.price_cap) = limit;
    const ExactPricingResult r = search_exact_pricing(s, solver, o);
    EXPECT_TRUE(r.converged);
    EXPECT_TRUE(r.attained);
    EXPECT_NEAR(r.supremum, optimum + cost, 1e-12);
    EXPECT_NEAR(r.leader_payoff, optimum + cost, 1e-12);
    const Measured m = measure(s, solver, r.best);
    EXPECT_TRUE(satisfies(o.constraints, m));
    EXPECT_NEAR(2 * r.best.alpha + r.best.beta, optimum, 1e-12);
    ASSERT_EQ(r.checks.size(), 1u);
    EXPECT_EQ(r.checks[0].name, field);
    EXPECT_TRUE(r.checks[0].holds);
    EXPECT_EQ(r.binding, std::vector<std::string>{field});
    ASSERT_TRUE(r.unconstrained);
    EXPECT_NEAR(r.unconstrained->leader_payoff, 3.2 + cost, 1e-12);
    EXPECT_EQ(r.unconstrained->best.alpha, 0.6);
    EXPECT_EQ(r.unconstrained->best.beta, 2);
  }
}

// The peak cap 1.5 on the same user forbids the second unit (D = 2): on the box of the open-
// boundary test the optimum moves to the region D = 1 (3α + β ≥ 6, α + β < 6), where U =
// (α + β)/2 + 0.5 − 0.05·2.5² is largest at (1.5, 4); on a box of D = 2 alone nothing is feasible.
TEST(ExactPricing, APeakCapMovesTheOptimumToAnotherRegionOrLeavesNoPrice) {
  const Scenario s = tiny({3}, 2, {1}, "alpha = 1\nbeta = 1\ngamma1 = 0.5\ngamma2 = 0.5\n", "[1, 0]");
  const DemandGameSolver solver(s);
  ExactPricingOptions o = box(0.5, 1.5, 1, 4);
  o.constraints.peak_cap = 1.5;
  const ExactPricingResult r = search_exact_pricing(s, solver, o);
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.attained);
  EXPECT_EQ(r.best.alpha, 1.5);
  EXPECT_EQ(r.best.beta, 4);
  EXPECT_NEAR(r.leader_payoff, 2.75 + 0.5 - 0.05 * 2.5 * 2.5, 1e-12);
  EXPECT_EQ(r.best_solution.outcomes[0].total_demand, 1);
  EXPECT_EQ(r.binding, std::vector<std::string>{"peak_cap"});

  o = box(0.5, 0.6, 1, 2);
  o.constraints.peak_cap = 1.5;
  try {
    search_exact_pricing(s, solver, o);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.key(), "constraints");
    const std::string m = e.what();
    EXPECT_NE(m.find("no price in the box satisfies them (the branch and bound proved it)"), std::string::npos) << m;
    EXPECT_NE(m.find("peak_cap is 2 against its limit 1.5"), std::string::npos) << m;
  }
}

// Random tiny instances under each constraint alone and all at once, limits drawn between the
// box's extremes: the constrained supremum is ≥ U at every feasible point of a 301 × 301 grid and
// close to the best of them; the returned point satisfies every constraint (measured on its own
// solve) and is within the tolerance of the supremum; no constraint raises U above the
// unconstrained search, and one binds exactly when the unconstrained answer breaks it.
TEST(ExactPricing, UnderConstraintsTheSupremumBoundsEveryFeasibleGridPoint) {
  std::mt19937_64 rng(2027);
  std::uniform_real_distribution<double> theta(1.5, 3.5), fraction(0.3, 0.8);
  int searches = 0;
  for (int instance = 0; instance < 4; ++instance) {
    std::vector<double> th(2 + instance % 3);
    for (double& x : th) x = std::round(theta(rng) * 100) / 100;
    const std::vector<double> forecast = instance % 2 ? std::vector<double>{1.5} : std::vector<double>{1, 2};
    const Scenario s = tiny(th, 2 + instance % 3, forecast);
    const DemandGameSolver solver(s);
    const int m = 301;
    struct Point {
      PricingRule rule;
      Measured measured;
      double payoff;
    };
    std::vector<Point> grid;
    double revenue_lo = std::numeric_limits<double>::infinity(), revenue_hi = 0, top_hi = 0, peak_hi = 0;
    for (int i = 0; i < m; ++i)
      for (int j = 0; j < m; ++j) {
        PricingRule r = s.pricing;
        r.alpha = 0.5 + 3.5 * i / (m - 1);
        r.beta = 0.5 + 3.5 * j / (m - 1);
        const Measured x = measure(s, solver, r);
        revenue_lo = std::min(revenue_lo, x.revenue);
        revenue_hi = std::max(revenue_hi, x.revenue);
        top_hi = std::max(top_hi, x.top_price);
        peak_hi = std::max(peak_hi, x.peak);
        grid.push_back({r, x, payoff_at(s, solver, r)});
      }
    TariffConstraints all;
    all.revenue_min = revenue_lo + 0.2 * (revenue_hi - revenue_lo);
    all.revenue_max = revenue_lo + fraction(rng) * (revenue_hi - revenue_lo);
    all.price_cap = fraction(rng) * top_hi + 0.2;
    all.peak_cap = fraction(rng) * peak_hi + 0.5;
    std::vector<std::pair<std::string, TariffConstraints>> sets{{"all", all}};
    for (const auto& [field, v] : all.given()) {
      TariffConstraints one;
      (field == "revenue_min"   ? one.revenue_min
       : field == "revenue_max" ? one.revenue_max
       : field == "price_cap"   ? one.price_cap
                                : one.peak_cap) = v;
      sets.emplace_back(field, one);
    }
    for (const auto& [name, constraints] : sets) {
      double best = -std::numeric_limits<double>::infinity();
      for (const Point& p : grid)
        if (satisfies(constraints, p.measured)) best = std::max(best, p.payoff);
      if (!std::isfinite(best)) continue;  // limits no grid point meets
      ++searches;
      ExactPricingOptions o = box(0.5, 4, 0.5, 4);
      o.constraints = constraints;
      const ExactPricingResult r = search_exact_pricing(s, solver, o);
      const double scale = std::max(1.0, std::abs(best));
      SCOPED_TRACE(fmt::format("instance {}, {}: sup {}, U {}, feasible grid best {}", instance, name, r.supremum,
                               r.leader_payoff, best));
      EXPECT_TRUE(r.converged);
      EXPECT_GE(r.supremum, best - 1e-12 * scale);
      EXPECT_LE(r.supremum - best, 2e-2 * scale);
      EXPECT_GE(r.leader_payoff, best - 1e-9 * scale);
      EXPECT_GE(r.leader_payoff, r.supremum - 1e-9 * std::max(1.0, std::abs(r.leader_payoff)) - 1e-12 * scale);
      EXPECT_EQ(r.leader_payoff, payoff_at(s, solver, r.best));
      EXPECT_TRUE(satisfies(constraints, measure(s, solver, r.best)));
      EXPECT_EQ(r.checks.size(), constraints.given().size());
      EXPECT_TRUE(feasible(r.checks));
      ASSERT_TRUE(r.unconstrained);
      EXPECT_LE(r.supremum, r.unconstrained->supremum + 1e-12 * scale);
      EXPECT_EQ(r.binding.empty(), satisfies(constraints, measure(s, solver, r.unconstrained->best), 0));
    }
  }
  EXPECT_GE(searches, 16);  // of the 20 sets, those some grid point meets
}

// Bills are refused (a group's demand is not monotone in the prices); revenue with the
// per-stage rule is refused (it couples the stages' problems).
TEST(ExactPricing, ConstraintsItCannotTakeAreRefusedNamingTheirKey) {
  auto key = [](const Scenario& s, const ExactPricingOptions& o) {
    const DemandGameSolver solver(s);
    try {
      search_exact_pricing(s, solver, o);
    } catch (const SettingsError& e) {
      return e.key() + ": " + e.what();
    }
    return std::string("no error");
  };
  const Scenario study = tiny({2.1, 2.9}, 2, {1, 2});
  ExactPricingOptions o = box(0.5, 4, 0.5, 4);
  o.constraints.bill_increase_max = 0.05;
  EXPECT_EQ(key(study, o).rfind("bill_increase_max: ", 0), 0u) << key(study, o);
  const Scenario per_stage =
      tiny({2.1, 2.9}, 2, {1, 2}, "rule = \"per-stage\"\nalpha = [1, 1]\nbeta = [1, 1]\ngamma1 = 0.5\ngamma2 = 0.5\n");
  o = box(0.5, 4, 0.5, 4);
  o.constraints.revenue_max = 10;
  EXPECT_EQ(key(per_stage, o).rfind("revenue_max: ", 0), 0u) << key(per_stage, o);
  EXPECT_NE(key(per_stage, o).find("couples the stages"), std::string::npos);
  o.constraints.revenue_max.reset();
  o.constraints.peak_cap = 100;  // stage by stage: taken
  EXPECT_EQ(key(per_stage, o), "no error");
}

}  // namespace
}  // namespace smg
