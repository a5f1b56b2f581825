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
// A learned policy of the storage game G1 gives only E[D | t, e] and E[P | t, e]; revenue,
// surplus and controllable energy need the distribution of D and are left out there.

#include <optional>
#include <vector>

#include "smg/demand_game/demand_game_solution.hpp"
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
};

/// From the outcomes of a demand-game solution (or any tariff's, e.g. flat_tariff.hpp): one
/// total demand and price per stage game, s = t·L + l. `users_value` = Σ_i V_i if known.
DemandResponseIndicators demand_response_indicators(const std::vector<StageOutcome>& outcomes, int stages,
                                                    const std::optional<LeaderCosts>& costs,
                                                    std::optional<double> users_value);

/// From an evaluated policy of the storage game: the load curve, peak, PAR and energy from
/// E[D | t, e], U and Σ_i V_i as evaluated; revenue, surplus and controllable energy absent.
DemandResponseIndicators demand_response_indicators(const ProfileEvaluation& evaluation, int stages);

}  // namespace smg
