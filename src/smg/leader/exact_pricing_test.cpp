#include "smg/leader/exact_pricing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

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

}  // namespace
}  // namespace smg
