#pragma once
// The aggregator's costs (docs/model.md 2.3): unit cost C of controllable generation, penalty
// weight k and target r0 for controllable generation e_C = d − e, and the leader's stage payoff
// they define, in one place for every solver and evaluation:
//   stage payoff  P(D, e)·D − C·(D − e) − ½·k·(D − e − r0)²,  P = a(e)·D + b(e).
// The demand game G2 gives one D per stage game; the storage game G1 a distribution of D
// (users independent given the renewable path), whose mean and variance fix the expectation.

namespace smg {

struct LeaderCosts {
  double unit_cost = 1;  ///< C > 0
  double penalty = 0.1;  ///< k > 0
  double target = 0;     ///< r0

  /// Throws smg::Error (keys "leader.unit_cost", …) on non-finite or non-positive C, k.
  void validate() const;
};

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

}  // namespace smg
