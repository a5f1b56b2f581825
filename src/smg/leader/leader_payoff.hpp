#pragma once
// The leader's expected payoff (SPEC 2.3) from the stage outcomes of a G2 solution:
//   U = Σ_{t,e} Pr(e^t = e) · ( P·d − C·(d − e) − ½·k·(d − e − r0)² ).

#include <vector>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/model/leader_costs.hpp"

namespace smg {

double expected_leader_payoff(const LeaderCosts& costs, const std::vector<StageOutcome>& outcomes);

}  // namespace smg
