#pragma once
// JSON documents of results. Key names are part of the interface (docs/output-format.md).

#include <nlohmann/json.hpp>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/leader/pricing_search.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

using Json = nlohmann::ordered_json;

/// A price rule as a scenario's [pricing] gives it: {alpha, beta, gamma1, gamma2} for the study rule
/// (no "rule" key, its bytes unchanged), else "rule" and the family's keys.
Json pricing_rule_json(const PricingRule& p);

/// `smg solve`: metadata (results/metadata.hpp), stages (t and level 1-based, omega, e,
/// probability, total_demand, price, controllable, potential, ne_gap and, if `per_user`,
/// demands), ne_gap, leader_payoff, solver, …; with `per_user` also the per-user values.
Json solution_json(const Scenario& scenario, const DemandGameSolution& solution, bool per_user, const Json& metadata);

/// The best point's stage games as price.json gives them (t, level 1-based; e, probability,
/// total demand, price, controllable generation).
Json best_stages_json(const std::vector<StageOutcome>& outcomes);

/// `smg price`: metadata, grid (alpha, beta, leader_payoff), best (alpha, beta,
/// leader_payoff, on_grid_edge, …).
Json pricing_json(const Scenario& scenario, const PricingSearchResult& result, const Json& metadata);

}  // namespace smg
