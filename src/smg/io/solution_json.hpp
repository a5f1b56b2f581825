#pragma once
// JSON documents of results. Key names are part of the interface (docs/output-format.md).

#include <nlohmann/json.hpp>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/leader/pricing_search.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

using Json = nlohmann::ordered_json;

/// `smg solve`: stages (t 1-based, e, omega, probability, total_demand, price, controllable,
/// potential, ne_gap and, if `per_user`, demands), ne_gap, leader_payoff, solver, …;
/// with `per_user` also the per-user values.
Json solution_json(const Scenario& scenario, const DemandGameSolution& solution, bool per_user);

/// `smg price`: grid (alpha, beta, leader_payoff), best (alpha, beta, leader_payoff, …).
Json pricing_json(const Scenario& scenario, const PricingSearchResult& result);

}  // namespace smg
