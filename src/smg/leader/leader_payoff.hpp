#pragma once
// The leader's objective U = Σ_{t,e} Pr(e^t = e) · E[stage payoff] (docs/model.md 2.3) of a
// demand-game solution; the stage payoff itself is a model formula (model/leader_costs.hpp).

#include <optional>
#include <vector>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/model/leader_costs.hpp"

namespace smg {

/// U of a G2 solution: Σ_s Pr_s · stage payoff at its total demand and price.
double expected_leader_payoff(const LeaderCosts& costs, const std::vector<StageOutcome>& outcomes);

/// U of a G2 solution if the leader has costs, else nothing.
std::optional<double> leader_payoff(const std::optional<LeaderCosts>& costs, const DemandGameSolution& solution);

}  // namespace smg
