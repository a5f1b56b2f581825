#include "smg/leader/indicators.hpp"

#include <gtest/gtest.h>

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/leader_payoff.hpp"

namespace smg {
namespace {

StageOutcome outcome(int t, double probability, double e, double demand, double price) {
  StageOutcome o;
  o.t = t;
  o.probability = probability;
  o.e = e;
  o.total_demand = demand;
  o.price = price;
  o.controllable = demand - e;
  return o;
}

// Two stages × two levels, numbers chosen to be summed by hand.
const std::vector<StageOutcome> kOutcomes = {
    outcome(0, 0.25, 10, 12, 2.0),  // D > e: 2 units bought from controllable generation
    outcome(0, 0.75, 6, 4, 1.0),    // D < e: 2 units of renewable surplus
    outcome(1, 0.5, 3, 8, 3.0),     //
    outcome(1, 0.5, 9, 0, 0.5)};    // nobody buys: 9 units of surplus

TEST(DemandResponseIndicators, MatchHandComputedSumsOnTwoStages) {
  const LeaderCosts costs{1, 0.1, 2};
  const DemandResponseIndicators r = demand_response_indicators(kOutcomes, 2, costs, 7.5);
  // E[D^1] = 0.25·12 + 0.75·4 = 6; E[D^2] = 0.5·8 = 4.
  ASSERT_EQ(r.expected_demand.size(), 2u);
  EXPECT_DOUBLE_EQ(r.expected_demand[0], 6);
  EXPECT_DOUBLE_EQ(r.expected_demand[1], 4);
  EXPECT_DOUBLE_EQ(r.expected_price[0], 0.25 * 2 + 0.75 * 1);
  EXPECT_DOUBLE_EQ(r.expected_price[1], 0.5 * 3 + 0.5 * 0.5);
  EXPECT_DOUBLE_EQ(r.expected_renewable[0], 0.25 * 10 + 0.75 * 6);
  EXPECT_DOUBLE_EQ(r.expected_renewable[1], 6);
  EXPECT_DOUBLE_EQ(r.peak_demand, 6);
  EXPECT_EQ(r.peak_stage, 0);
  EXPECT_DOUBLE_EQ(r.average_demand, 5);
  EXPECT_DOUBLE_EQ(*r.peak_to_average, 6.0 / 5.0);
  EXPECT_DOUBLE_EQ(r.energy, 10);
  // Revenue Σ Pr·P·D = 0.25·24 + 0.75·4 + 0.5·24 + 0 = 21.
  EXPECT_DOUBLE_EQ(*r.revenue, 21);
  EXPECT_DOUBLE_EQ(*r.average_price, 2.1);
  // Surplus Σ Pr·max(e − D, 0) = 0.75·2 + 0.5·9 = 6; controllable Σ Pr·max(D − e, 0) = 0.25·2 + 0.5·5 = 3.
  EXPECT_DOUBLE_EQ(*r.surplus_renewable, 6);
  EXPECT_DOUBLE_EQ(*r.controllable_energy, 3);
  EXPECT_DOUBLE_EQ(*r.users_value, 7.5);
  EXPECT_DOUBLE_EQ(*r.leader_payoff, expected_leader_payoff(costs, kOutcomes));
  // And U by hand: Σ Pr·(P·D − C·(D − e) − ½k(D − e − r0)²).
  const double u = 0.25 * (24 - 2 - 0.05 * 0 * 0) + 0.75 * (4 + 2 - 0.05 * 16) + 0.5 * (24 - 5 - 0.05 * 9) +
                   0.5 * (0 + 9 - 0.05 * 121);
  EXPECT_NEAR(*r.leader_payoff, u, 1e-12);
}

TEST(DemandResponseIndicators, LeaveOutWhatIsNotKnown) {
  const DemandResponseIndicators r = demand_response_indicators(kOutcomes, 2, std::nullopt, std::nullopt);
  EXPECT_FALSE(r.leader_payoff);
  EXPECT_FALSE(r.users_value);
  // Nobody buys anything: no PAR and no average price.
  const DemandResponseIndicators none =
      demand_response_indicators({outcome(0, 1, 5, 0, 1), outcome(1, 1, 5, 0, 1)}, 2, std::nullopt, std::nullopt);
  EXPECT_EQ(none.peak_demand, 0);
  EXPECT_FALSE(none.peak_to_average);
  EXPECT_FALSE(none.average_price);
  EXPECT_DOUBLE_EQ(*none.revenue, 0);
  EXPECT_DOUBLE_EQ(*none.surplus_renewable, 10);
}

TEST(DemandResponseIndicators, PeakTiesGoToTheFirstStage) {
  const DemandResponseIndicators r = demand_response_indicators(
      {outcome(0, 1, 5, 3, 1), outcome(1, 1, 5, 4, 1), outcome(2, 1, 5, 4, 1)}, 3, std::nullopt, std::nullopt);
  EXPECT_EQ(r.peak_stage, 1);
  EXPECT_DOUBLE_EQ(*r.peak_to_average, 4 / (11.0 / 3));
}

TEST(DemandResponseIndicators, FromAStorageGameEvaluationTheMeansAndItsSales) {
  ProfileEvaluation e;
  e.values = {1.5, 2.5};
  e.leader_payoff = 4;
  e.sales = {8, 0.5, 2.5, 0.25};
  e.stages = {{0, 0, 10, 0.5, 2, 1}, {0, 1, 6, 0.5, 4, 2}, {1, 0, 3, 1.0, 1, 3}, {1, 1, 9, 0.0, 0, 0}};
  const DemandResponseIndicators r = demand_response_indicators(e, 2, {2, 3});
  EXPECT_DOUBLE_EQ(r.expected_demand[0], 3);
  EXPECT_DOUBLE_EQ(r.expected_demand[1], 1);
  EXPECT_DOUBLE_EQ(r.expected_price[0], 1.5);
  EXPECT_DOUBLE_EQ(r.expected_renewable[1], 3);
  EXPECT_DOUBLE_EQ(*r.peak_to_average, 1.5);
  EXPECT_DOUBLE_EQ(*r.users_value, 2 * 1.5 + 3 * 2.5);  // a member's value times the class's count
  EXPECT_DOUBLE_EQ(*r.leader_payoff, 4);
  EXPECT_DOUBLE_EQ(*r.revenue, 8);
  EXPECT_DOUBLE_EQ(*r.average_price, 2);  // 8 / (3 + 1)
  EXPECT_DOUBLE_EQ(*r.surplus_renewable, 0.5);
  EXPECT_DOUBLE_EQ(*r.controllable_energy, 2.5);
  EXPECT_DOUBLE_EQ(*r.demand_spread, 0.25);
  EXPECT_FALSE(r.revenue_standard_error);  // exact
  e.sales_standard_errors = SalesTotals{0.1, 0.2, 0.3, 0.4};
  const DemandResponseIndicators mc = demand_response_indicators(e, 2, {2, 3});
  EXPECT_DOUBLE_EQ(*mc.revenue_standard_error, 0.1);
  EXPECT_DOUBLE_EQ(*mc.surplus_standard_error, 0.2);
  EXPECT_DOUBLE_EQ(*mc.controllable_standard_error, 0.3);
}

// On a solved scenario the indicators agree with the solution's own numbers.
TEST(DemandResponseIndicators, AgreeWithTheDemandGameSolution) {
  const Scenario s = parse_scenario(R"(
[renewables]
forecast = [4, 9, 6]
levels = [1, 0, -1]
transition = [[0.5, 0.25, 0.25], [0.2, 0.6, 0.2], [0.1, 0.3, 0.6]]
[pricing]
alpha = 1
beta = 0.5
gamma1 = 1
gamma2 = 1
[leader]
unit_cost = 0.2
penalty = 0.1
target = 1
[[users]]
theta = [0.7, 0.9, 1.2, 1.6]
dmax = 3
)",
                                    "solved");
  DemandGameSolution sol = DemandGameSolver(s).solve(s.pricing, {});
  double values = 0;
  for (double v : sol.values) values += v;
  const DemandResponseIndicators r = demand_response_indicators(sol.outcomes, 3, s.leader, values);
  EXPECT_NEAR(*r.leader_payoff, *leader_payoff(s.leader, sol), 1e-12);
  // Users' value + revenue = Σ Pr·Σ_i θ_i d_i (payoffs θ·d − P·d summed over users).
  double utility = 0;
  for (const StageOutcome& o : sol.outcomes) {
    double u = 0;
    for (std::size_t i = 0; i < 4; ++i) u += s.users.theta[i] * sol.demand(o.t * 3 + o.level, i);
    utility += o.probability * u;
  }
  EXPECT_NEAR(*r.users_value + *r.revenue, utility, 1e-9);
  // Energy bought from controllable generation minus surplus = E[Σ_t (D − e)].
  double net = 0;
  for (const StageOutcome& o : sol.outcomes) net += o.probability * o.controllable;
  EXPECT_NEAR(*r.controllable_energy - *r.surplus_renewable, net, 1e-12);
}

}  // namespace
}  // namespace smg
