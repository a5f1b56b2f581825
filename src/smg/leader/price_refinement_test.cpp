#include "smg/leader/price_refinement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "smg/app/price.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/exact_pricing.hpp"
#include "smg/leader/leader_payoff.hpp"
#include "smg/leader/tariff_constraints.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/util/error.hpp"
#include "storage_test_games.hpp"

namespace smg {
namespace {

RefinementOptions box(RefinementMethod method, double low = 0.5, double high = 4) {
  RefinementOptions o;
  o.method = method;
  o.alpha = RefinedParameter{low, high, 0};
  o.beta = RefinedParameter{low, high, 0};
  o.max_evaluations = 300;
  return o;
}

PricingRule at(double alpha, double beta) { return PricingRule{alpha, beta, 1, 1}; }

class RefinementMethods : public ::testing::TestWithParam<RefinementMethod> {};

TEST_P(RefinementMethods, FindsTheMaximumOfASmoothObjectiveInsideTheBounds) {
  const auto objective = [](const PricingRule& p) {
    return RefinementValue{-(p.alpha - 2.3) * (p.alpha - 2.3) - 2 * (p.beta - 1.7) * (p.beta - 1.7), true};
  };
  const RefinementResult r = refine_pricing(at(1, 1), objective(at(1, 1)).leader_payoff, objective, box(GetParam()));
  EXPECT_TRUE(r.improved);
  EXPECT_NEAR(r.best.alpha, 2.3, 1e-3);
  EXPECT_NEAR(r.best.beta, 1.7, 1e-3);
  EXPECT_LE(r.evaluations, 300);
  EXPECT_EQ(r.trace.size(), static_cast<std::size_t>(r.evaluations));
  EXPECT_EQ(r.best.gamma1, 1);  // not refined
}

TEST_P(RefinementMethods, NeverReturnsAPointWorseThanTheStart) {
  // The start is the maximum: every other point is worse, and the search must keep the start.
  const auto peak = [](const PricingRule& p) {
    return RefinementValue{p.alpha == 2 && p.beta == 2 ? 1.0 : -std::abs(p.alpha - 2) - std::abs(p.beta - 2), true};
  };
  const RefinementResult r = refine_pricing(at(2, 2), 1.0, peak, box(GetParam()));
  EXPECT_FALSE(r.improved);
  EXPECT_EQ(r.best_payoff, 1.0);
  EXPECT_EQ(r.best.alpha, 2);
  EXPECT_EQ(r.best.beta, 2);
  // Better points that are not admissible (the lower level missed its tolerance) are not taken.
  const auto inadmissible = [](const PricingRule& p) { return RefinementValue{p.alpha + p.beta, false}; };
  const RefinementResult s = refine_pricing(at(1, 1), 0.0, inadmissible, box(GetParam()));
  EXPECT_FALSE(s.improved);
  EXPECT_EQ(s.best_payoff, 0.0);
  EXPECT_GT(s.evaluations, 0);
}

INSTANTIATE_TEST_SUITE_P(NLopt, RefinementMethods,
                         ::testing::Values(RefinementMethod::NelderMead, RefinementMethod::Bobyqa,
                                           RefinementMethod::Subplex));

TEST(Refinement, AnErrorOfTheObjectiveReachesTheCaller) {
  const auto failing = [](const PricingRule&) -> RefinementValue { throw Error("lower level failed"); };
  for (RefinementMethod method : {RefinementMethod::NelderMead, RefinementMethod::Bobyqa, RefinementMethod::Subplex,
                                  RefinementMethod::Cobyla})  // COBYLA solves the start first, on its own
    EXPECT_THROW(refine_pricing(at(1, 1), 0, failing, box(method)), Error) << to_string(method);
  // An error at a later point (inside NLopt's callbacks) reaches the caller too.
  int calls = 0;
  const auto later = [&calls](const PricingRule& p) -> RefinementValue {
    if (++calls == 3) throw Error("lower level failed");
    return RefinementValue{p.alpha, true, std::nullopt, {1.0}};
  };
  EXPECT_THROW(refine_pricing(at(1, 1), 0, later, box(RefinementMethod::Cobyla)), Error);
}

TEST(Refinement, RejectsBadBounds) {
  RefinementOptions o = box(RefinementMethod::NelderMead);
  o.alpha = RefinedParameter{3, 2, 0};
  EXPECT_THROW(validate_refinement(o, at(2.5, 1)), SettingsError);
  o.alpha = RefinedParameter{0, 2, 0};
  EXPECT_THROW(validate_refinement(o, at(1, 1)), SettingsError);
  o.alpha = RefinedParameter{2, 3, 0};
  EXPECT_THROW(validate_refinement(o, at(1, 1)), SettingsError) << "the start lies outside";
  o = box(RefinementMethod::Bobyqa);
  o.beta.reset();
  EXPECT_THROW(validate_refinement(o, at(1, 1)), SettingsError) << "bobyqa needs two parameters";
  EXPECT_THROW(validate_refinement(box(RefinementMethod::NelderMead, 1, 1), at(1, 1)), SettingsError)
      << "nothing to search";
  o = box(RefinementMethod::NelderMead);
  o.max_evaluations = 0;
  EXPECT_THROW(validate_refinement(o, at(1, 1)), SettingsError);
}

// G2 on the study's 50-user scenario: the refinement of the grid's best point is at least as
// good as the grid's best, and its certificate is an equilibrium of the refined prices.
TEST(Refinement, OnTheDemandGameIsAtLeastTheGridsBest) {
  const Scenario s = load_scenario(SMG_SOURCE_DIR "/scenarios/example2_50_users.toml");
  app::PriceSettings settings;
  settings.alpha = {{15, 17, 19, 21, 23}};
  settings.beta = {{16, 18, 20, 22, 24}};
  settings.refine = "nelder-mead";
  settings.refine_max_evaluations = 60;
  const app::PriceResult r = app::price(s, settings);
  ASSERT_TRUE(r.refinement);
  EXPECT_GE(r.refinement->search.best_payoff, r.best_payoff());
  EXPECT_LE(r.refinement->search.evaluations, 60);
  ASSERT_TRUE(r.refinement->demand);
  ASSERT_TRUE(r.refinement->demand->leader_payoff);
  EXPECT_NEAR(*r.refinement->demand->leader_payoff, r.refinement->search.best_payoff,
              1e-9 * std::abs(r.refinement->search.best_payoff));
}


// A per-stage start is refined in every stage's α_t and β_t (each within the α and β ranges);
// γ stays shared. The objective's maximum is a different (α_t, β_t) at each stage.
TEST(Refinement, APerStageStartSearchesEveryStagesAlphaAndBeta) {
  const std::vector<double> a{1.2, 2.5, 3.1}, b{0.8, 1.9, 3.6};
  const auto objective = [&](const PricingRule& p) {
    double v = 0;
    for (std::size_t t = 0; t < a.size(); ++t)
      v -= (p.stage_alpha[t] - a[t]) * (p.stage_alpha[t] - a[t]) + (p.stage_beta[t] - b[t]) * (p.stage_beta[t] - b[t]);
    return RefinementValue{v, true};
  };
  const PricingRule start = at(2, 2).as_per_stage(3);
  for (RefinementMethod method : {RefinementMethod::Bobyqa, RefinementMethod::Subplex}) {
    RefinementOptions o = box(method);
    o.max_evaluations = 2000;
    o.relative_tolerance = 1e-9;
    const RefinementResult r = refine_pricing(start, objective(start).leader_payoff, objective, o);
    ASSERT_EQ(r.best.family, PriceRuleFamily::PerStage);
    for (std::size_t t = 0; t < a.size(); ++t) {
      EXPECT_NEAR(r.best.stage_alpha[t], a[t], 1e-3) << to_string(method) << " stage " << t;
      EXPECT_NEAR(r.best.stage_beta[t], b[t], 1e-3) << to_string(method) << " stage " << t;
    }
    EXPECT_EQ(r.best.alpha, 2);  // the study fields are not the per-stage rule's prices
    EXPECT_EQ(r.best.gamma1, 1);
    for (const RefinementEvaluation& e : r.trace)
      for (std::size_t t = 0; t < a.size(); ++t) {
        EXPECT_GE(e.pricing.stage_alpha[t], 0.5);
        EXPECT_LE(e.pricing.stage_alpha[t], 4);
      }
  }
}

TEST(Refinement, APerStageStartMustLieInsideTheBoundsAtEveryStage) {
  PricingRule start = at(2, 2).as_per_stage(3);
  start.stage_alpha[2] = 5;  // above the α range at one stage only
  EXPECT_THROW(validate_refinement(box(RefinementMethod::Subplex), start), SettingsError);
  // γ given per stage is not refined.
  PricingRule per_stage_gamma = at(2, 2).as_per_stage(3);
  per_stage_gamma.stage_gamma1 = {1, 1, 1};
  RefinementOptions o = box(RefinementMethod::Subplex);
  o.gamma1 = RefinedParameter{0.5, 2, 0};
  EXPECT_THROW(validate_refinement(o, per_stage_gamma), SettingsError);
  o.gamma1.reset();
  EXPECT_NO_THROW(validate_refinement(o, per_stage_gamma));
  // Other families have no per-stage form.
  PricingRule two_tier = at(2, 2);
  two_tier.family = PriceRuleFamily::TwoTier;
  EXPECT_THROW(two_tier.as_per_stage(3), Error);
}

// G2, per stage: the refinement from the grid's best study point is at least the grid's best and
// at most the exact per-stage optimum over the same box (the global one, docs/model.md 4.7a), and
// its U is an independent solve's at the refined prices.
TEST(Refinement, PerStageOnTheDemandGameLiesBetweenTheGridsBestAndTheExactOptimum) {
  const Scenario s = load_scenario(SMG_SOURCE_DIR "/scenarios/example2_50_users.toml");
  app::PriceSettings settings;
  settings.alpha = {{15, 20, 25}};
  settings.beta = {{15, 20, 25}};
  settings.refine = "sbplx";
  settings.refine_per_stage = true;
  settings.refine_max_evaluations = 300;
  const app::PriceResult r = app::price(s, settings);
  ASSERT_TRUE(r.refinement);
  const RefinementResult& x = r.refinement->search;
  EXPECT_EQ(x.start.family, PriceRuleFamily::PerStage);
  EXPECT_EQ(x.start.stage_alpha, std::vector<double>(7, r.search.best().alpha));
  EXPECT_GE(x.best_payoff, r.best_payoff());
  EXPECT_TRUE(x.improved) << "a per-stage rule beats the study rule's best grid point here";

  Scenario hourly = s;
  hourly.pricing = s.pricing.as_per_stage(7);
  const DemandGameSolver hourly_solver(hourly);
  ExactPricingOptions box;
  box.alpha_low = box.beta_low = 15;
  box.alpha_high = box.beta_high = 25;
  const ExactPricingResult exact = search_exact_pricing(hourly, hourly_solver, box);
  ASSERT_TRUE(exact.converged);
  EXPECT_LE(x.best_payoff, exact.supremum + 1e-9 * std::abs(exact.supremum));

  ASSERT_TRUE(r.refinement->demand);
  DemandGameOptions lower = r.lower;
  lower.profiles = false;
  const DemandGameSolution again = DemandGameSolver(s).solve(x.best, lower);
  EXPECT_NEAR(expected_leader_payoff(*s.leader, again.outcomes), x.best_payoff, 1e-9 * std::abs(x.best_payoff));
}

// G1, per stage: every evaluation is warm-started from the best grid point's equilibrium, so the
// per-stage start with α_t = α, β_t = β is the grid's best point (the same U); the answer
// reached the NashConv tolerance, and learning again at its prices gives its U.
TEST(Refinement, PerStageOnTheStorageGameStartsAtTheGridsBestAndEndsAtAnEquilibrium) {
  testing::TinyGameSpec spec;
  spec.stages = 3;
  spec.levels = 2;
  const Scenario s = testing::tiny_scenario(11, spec);
  app::PriceSettings settings;
  settings.alpha = {{0.5, 1.0}};
  settings.beta = {{0.5, 1.0}};
  settings.refine = "sbplx";
  settings.refine_per_stage = true;
  settings.refine_max_evaluations = 40;
  const app::PriceResult r = app::price(s, settings);
  ASSERT_TRUE(r.storage);
  ASSERT_TRUE(r.refinement);
  ASSERT_TRUE(r.refinement->storage);
  const RefinementResult& x = r.refinement->search;
  const StoragePricingOptions options = settings.storage_options(s);
  const StorageEquilibrium at_start =
      solve_storage_equilibrium(s, x.start, options, &r.storage->best.learning);
  const StorageEquilibrium grid_best =
      solve_storage_equilibrium(s, r.storage->best.pricing, options, &r.storage->best.learning);
  EXPECT_EQ(at_start.leader_payoff(), grid_best.leader_payoff());
  EXPECT_GE(x.best_payoff, r.storage->best_point().leader_payoff);
  for (const RefinementEvaluation& e : x.trace) {  // every evaluated point carries its NashConv
    ASSERT_TRUE(e.value.nashconv);
    if (e.value.admissible) {
      EXPECT_LE(*e.value.nashconv, settings.nashconv_tolerance);
    }
  }
  const StorageEquilibrium& answer = *r.refinement->storage;
  EXPECT_TRUE(answer.learning.converged);
  EXPECT_LE(answer.nashconv(), settings.nashconv_tolerance);
  EXPECT_EQ(answer.pricing.family, PriceRuleFamily::PerStage);  // improved or not: the same prices, per stage
  const StorageEquilibrium again = solve_storage_equilibrium(s, answer.pricing, options, &r.storage->best.learning);
  EXPECT_EQ(again.leader_payoff(), answer.leader_payoff());
}

TEST(Refinement, PerStageNeedsARefinementAndTheStudyRule) {
  app::PriceSettings settings;
  settings.refine_per_stage = true;
  EXPECT_THROW(settings.validate(), SettingsError);
  settings.refine = "sbplx";
  EXPECT_NO_THROW(settings.validate());
  Scenario s = load_scenario(SMG_SOURCE_DIR "/tests/data/tariffs/two_tier_50_users.toml");
  settings.alpha = {{19, 21}};
  settings.beta = {{19, 21}};
  settings.lower.solver = "fip";
  try {
    app::price(s, settings);
    ADD_FAILURE() << "a two-tier rule has no per-stage form";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pricing.rule"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("refine_per_stage"), std::string::npos) << e.what();
  }
}

// COBYLA is told the constraints: the maximum of a concave U on the half-plane α + β ≤ 4 is its
// projection (2, 2) (hand-computed: the gradient of U is normal to the line there), reached
// within the tolerance and never by an infeasible point; the other methods only filter.
TEST(Refinement, CobylaKeepsToTheConstraintsItIsTold) {
  const auto objective = [](const PricingRule& p) {
    RefinementValue v{-(p.alpha - 3) * (p.alpha - 3) - (p.beta - 3) * (p.beta - 3), true};
    const double slack = 4 - p.alpha - p.beta;
    v.admissible = slack >= -1e-12;
    v.slacks = {slack / 4};
    return v;
  };
  RefinementOptions o = box(RefinementMethod::Cobyla);
  o.relative_tolerance = 1e-10;
  o.max_evaluations = 500;
  const RefinementResult r = refine_pricing(at(1, 1), objective(at(1, 1)).leader_payoff, objective, o);
  EXPECT_TRUE(r.improved);
  EXPECT_NEAR(r.best.alpha, 2, 1e-4);
  EXPECT_NEAR(r.best.beta, 2, 1e-4);
  EXPECT_LE(r.best.alpha + r.best.beta, 4 + 1e-12);
  ASSERT_FALSE(r.trace.empty());
  EXPECT_EQ(r.trace.front().pricing.alpha, 1);  // the start is solved first, for the constraints' count
  EXPECT_EQ(r.trace.size(), static_cast<std::size_t>(r.evaluations));
  // Without constraints COBYLA is an unconstrained local search.
  const auto free = [](const PricingRule& p) {
    return RefinementValue{-(p.alpha - 3) * (p.alpha - 3) - (p.beta - 3) * (p.beta - 3), true};
  };
  const RefinementResult u = refine_pricing(at(1, 1), free(at(1, 1)).leader_payoff, free, o);
  EXPECT_NEAR(u.best.alpha, 3, 1e-4);
  EXPECT_NEAR(u.best.beta, 3, 1e-4);
}

// G2 under a revenue cap the grid's best breaks: COBYLA's answer holds every constraint (checked
// again on an independent solve), is at least the best feasible grid point, and every trace row's
// slacks are that point's constraint checks.
TEST(Refinement, CobylaOnTheDemandGameHoldsTheConstraintsAtItsAnswer) {
  const Scenario s = load_scenario(SMG_SOURCE_DIR "/scenarios/example2_50_users.toml");
  app::PriceSettings settings;
  settings.alpha = {{15, 17, 19, 21, 23, 25}};
  settings.beta = {{15, 17, 19, 21, 23, 25}};
  settings.refine = "cobyla";
  settings.refine_max_evaluations = 150;
  settings.refine_alpha_bounds = {{15, 25}};
  settings.refine_beta_bounds = {{15, 25}};
  settings.constraints.peak_cap = 190;
  const app::PriceResult r = app::price(s, settings);
  ASSERT_TRUE(r.refinement);
  const RefinementResult& x = r.refinement->search;
  EXPECT_GE(x.best_payoff, r.best_payoff());
  EXPECT_TRUE(feasible(r.refinement->checks));
  const DemandGameSolution again = DemandGameSolver(s).solve(x.best, r.lower);
  const std::vector<ConstraintCheck> checks = check_constraints(settings.constraints, again.outcomes, 7, {}, {});
  ASSERT_EQ(checks.size(), 1u);
  EXPECT_TRUE(checks[0].holds) << checks[0].value;
  for (const RefinementEvaluation& e : x.trace) {
    const DemandGameSolution at_e = DemandGameSolver(s).solve(e.pricing, r.lower);
    const ConstraintCheck c = check_constraints(settings.constraints, at_e.outcomes, 7, {}, {})[0];
    ASSERT_EQ(e.value.slacks.size(), 1u);
    EXPECT_DOUBLE_EQ(e.value.slacks[0], c.slack / 190);
    EXPECT_EQ(e.value.admissible, c.holds);
  }
}

}  // namespace
}  // namespace smg
