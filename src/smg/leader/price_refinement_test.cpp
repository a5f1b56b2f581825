#include "smg/leader/price_refinement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "smg/app/price.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/util/error.hpp"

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
  EXPECT_THROW(refine_pricing(at(1, 1), 0, failing, box(RefinementMethod::NelderMead)), Error);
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

}  // namespace
}  // namespace smg
