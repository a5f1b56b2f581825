#pragma once
// The baseline of demand response: a flat tariff, every unit at the same price p̄ at every
// stage. With linear utility H_i(c) = θ_i·c a user's payoff (θ_i − p̄)·d_i depends neither on
// the others nor on (t, e), so its best response is d_i = dmax_i if θ_i > p̄, else dmin_i
// (indifferent at θ_i = p̄: dmin_i, a fixed rule); storage changes nothing, the price never
// moves (c = d + b, b stays at b¹).
//   revenue-neutral p̄   Σ Pr·P·D / Σ Pr·D of a real-time-pricing equilibrium: the flat price
//                        at which the energy the users buy under real-time pricing brings the
//                        aggregator the same expected revenue (the usual revenue-neutral rate).

#include <cstdint>
#include <vector>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// Σ Pr·P·D / Σ Pr·D over `outcomes`. Throws smg::Error if the users buy nothing (Σ Pr·D = 0).
double revenue_neutral_flat_price(const std::vector<StageOutcome>& outcomes);

struct FlatTariffResponse {
  double price = 0;                    ///< p̄
  std::vector<std::int32_t> demands;   ///< d_i, the same at every stage game
  std::vector<double> values;          ///< V_i = T·(θ_i − p̄)·d_i (Σ_e Pr(t, e) = 1 at every t)
  std::vector<StageOutcome> outcomes;  ///< s = t·L + l: D = Σ_i d_i, a = 0, b = P = p̄, D − e
};

/// The users' response to a flat price p̄ > 0. Throws smg::Error if a user has a utility
/// table (the rule above needs linear utility) or p̄ is not a finite positive number.
FlatTariffResponse flat_tariff_response(const Scenario& scenario, double price);

/// The users' total demand Σ_i d_i(p) under a flat price p, at each of `prices`: their
/// demand curve. O(n log n) once, then O(log n) per price. Needs linear utility.
std::vector<double> flat_tariff_demand_curve(const Population& users, const std::vector<double>& prices);

}  // namespace smg
