#pragma once
// The leader's objective (docs/model.md 2.3), in one place for every solver and evaluation:
//   stage payoff  P(D, e)·D − C·(D − e) − ½·k·(D − e − r0)²,  P = a(e)·D + b(e);
//   U             Σ_{t,e} Pr(e^t = e) · E[stage payoff].
// The demand game G2 gives one D per stage game; the storage game G1 a distribution of D
// (users independent given the renewable path), whose mean and variance fix the expectation.

#include <optional>
#include <vector>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/model/leader_costs.hpp"

namespace smg {

/// The leader's payoff at one stage with total demand D, price P and renewable energy e.
inline double stage_leader_payoff(const LeaderCosts& costs, double price, double total_demand, double e) {
  const double controllable = total_demand - e;  // e_C = D − e
  const double miss = controllable - costs.target;
  return price * total_demand - costs.unit_cost * controllable - 0.5 * costs.penalty * miss * miss;
}

/// E[stage payoff] when D is random with mean E[D] and variance Var[D], P = a·D + b.
inline double expected_stage_leader_payoff(const LeaderCosts& costs, double mean, double variance, double a, double b,
                                           double e) {
  const double second = variance + mean * mean;  // E[D²]
  const double x = e + costs.target;             // (D − e − r0)² = (D − x)²
  return a * second + b * mean - costs.unit_cost * (mean - e) - 0.5 * costs.penalty * (second - 2 * x * mean + x * x);
}

/// U of a G2 solution: Σ_s Pr_s · stage payoff at its total demand and price.
double expected_leader_payoff(const LeaderCosts& costs, const std::vector<StageOutcome>& outcomes);

/// U of a G2 solution if the leader has costs, else nothing.
std::optional<double> leader_payoff(const std::optional<LeaderCosts>& costs, const DemandGameSolution& solution);

}  // namespace smg
