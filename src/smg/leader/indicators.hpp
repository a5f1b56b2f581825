#pragma once
// The standard demand-response indicators of a tariff and the users' response to it, from
// its stage games (t, e) with their reach probabilities Pr(t, e) (docs/model.md 2.3, 3.4):
//   E[D^t], E[P^t]  Σ_e Pr(t, e)·D(t, e) and Σ_e Pr(t, e)·P(t, e): the expected load curve and price
//   peak            max_t E[D^t] (the first stage on a tie)
//   PAR             peak / average, average = (1/T)·Σ_t E[D^t]
//   energy          Σ_{t,e} Pr·D: what the users buy over the horizon, in expectation
//   revenue         Σ_{t,e} Pr·P·D: the aggregator's expected income from the users
//   U               the leader's payoff (docs/model.md 2.3), with leader costs
//   users' value    Σ_i V_i
//   surplus         Σ_{t,e} Pr·max(e − D, 0): renewable energy the users do not take (curtailed or
//                   sold on; U counts it as negative controllable generation, −C·(D − e) > 0)
//   controllable    Σ_{t,e} Pr·max(D − e, 0): energy bought from controllable generation
//   bills           per [[users]] group, Σ_{t,e} Pr·P·Σ_{i ∈ group} d_i (leader/bills.hpp)
// A policy of the storage game G1 gives a random D^t (mixed actions, storage levels): revenue is
// exact from its mean and variance given the renewable path; surplus and controllable energy
// take D^t at its mean given the path, within `demand_spread` below the exact expectations
// (storage_game/evaluation.hpp, SalesTotals); Monte Carlo adds standard errors.

#include <optional>
#include <vector>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/leader/bills.hpp"
#include "smg/model/leader_costs.hpp"
#include "smg/storage_game/evaluation.hpp"

namespace smg {

struct DemandResponseIndicators {
  std::vector<double> expected_demand;     ///< E[D^t], t = 0..T−1
  std::vector<double> expected_price;      ///< E[P^t]
  std::vector<double> expected_renewable;  ///< E[e^t]
  double peak_demand = 0;
  int peak_stage = 0;  ///< 0-based t of the peak
  double average_demand = 0;
  std::optional<double> peak_to_average;  ///< absent when the average demand is 0
  double energy = 0;
  std::optional<double> revenue;
  std::optional<double> average_price;  ///< revenue / energy (absent without revenue or energy)
  std::optional<double> leader_payoff;
  std::optional<double> users_value;
  std::optional<double> surplus_renewable;
  std::optional<double> controllable_energy;
  /// How far below the exact E[Σ max(e − D, 0)] and E[Σ max(D − e, 0)] the two above may lie: 0
  /// for one D per stage game (G2), SalesTotals::spread for a G1 policy.
  std::optional<double> demand_spread;
  /// Monte Carlo only: standard errors of revenue, surplus_renewable and controllable_energy.
  std::optional<double> revenue_standard_error, surplus_standard_error, controllable_standard_error;
  /// Each [[users]] group's expected bill (leader/bills.hpp), when the users' demands are known
  /// (G2 profiles, the flat tariff); empty otherwise. Set by the caller, beside the rest.
  std::vector<GroupBill> bills;
};

/// From the outcomes of a demand-game solution (or any tariff's, e.g. flat_tariff.hpp): one
/// total demand and price per stage game, s = t·L + l. `users_value` = Σ_i V_i if known.
DemandResponseIndicators demand_response_indicators(const std::vector<StageOutcome>& outcomes, int stages,
                                                    const std::optional<LeaderCosts>& costs,
                                                    std::optional<double> users_value);

/// From an evaluated policy of the storage game with `counts` users per class: the load curve,
/// peak, PAR and energy from E[D | t, e]; the users' value Σ_i count_i·V_i; U, revenue, surplus
/// and controllable energy as evaluated.
DemandResponseIndicators demand_response_indicators(const ProfileEvaluation& evaluation, int stages,
                                                    const std::vector<double>& counts);

}  // namespace smg
