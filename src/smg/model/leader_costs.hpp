#pragma once
// The aggregator's costs (SPEC 2.3): unit cost C of controllable generation, penalty
// weight k and target r0 for controllable generation e_C = d − e.

namespace smg {

struct LeaderCosts {
  double unit_cost = 1;  ///< C > 0
  double penalty = 0.1;  ///< k > 0
  double target = 0;     ///< r0

  /// Leader payoff at one stage: P·d − C·(d − e) − ½·k·(d − e − r0)².
  double stage_payoff(double price, double total_demand, double e) const {
    const double controllable = total_demand - e;
    const double miss = controllable - target;
    return price * total_demand - unit_cost * controllable - 0.5 * penalty * miss * miss;
  }

  /// Throws smg::Error (keys "leader.unit_cost", …) on non-finite or non-positive C, k.
  void validate() const;
};

}  // namespace smg
