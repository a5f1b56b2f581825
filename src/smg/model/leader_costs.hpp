#pragma once
// The aggregator's costs (docs/model.md 2.3): unit cost C of controllable generation, penalty
// weight k and target r0 for controllable generation e_C = d − e. The payoff they define
// is in leader/leader_payoff.hpp.

namespace smg {

struct LeaderCosts {
  double unit_cost = 1;  ///< C > 0
  double penalty = 0.1;  ///< k > 0
  double target = 0;     ///< r0

  /// Throws smg::Error (keys "leader.unit_cost", …) on non-finite or non-positive C, k.
  void validate() const;
};

}  // namespace smg
