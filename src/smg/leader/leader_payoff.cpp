#include "smg/leader/leader_payoff.hpp"

namespace smg {

double expected_leader_payoff(const LeaderCosts& costs, const std::vector<StageOutcome>& outcomes) {
  double u = 0;
  for (const StageOutcome& o : outcomes) u += o.probability * costs.stage_payoff(o.price, o.total_demand, o.e);
  return u;
}

}  // namespace smg
