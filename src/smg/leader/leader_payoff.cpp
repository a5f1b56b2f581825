#include "smg/leader/leader_payoff.hpp"

namespace smg {

double expected_leader_payoff(const LeaderCosts& costs, const std::vector<StageOutcome>& outcomes) {
  double u = 0;
  for (const StageOutcome& o : outcomes) u += o.probability * stage_leader_payoff(costs, o.price, o.total_demand, o.e);
  return u;
}

std::optional<double> leader_payoff(const std::optional<LeaderCosts>& costs, const DemandGameSolution& solution) {
  if (!costs) return std::nullopt;
  return expected_leader_payoff(*costs, solution.outcomes);
}

}  // namespace smg
