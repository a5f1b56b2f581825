#pragma once
// JSON documents of results. Key names are part of the interface (docs/output-format.md).

#include <optional>
#include <ostream>
#include <string>
#include <vector>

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
/// Built in memory (Python, tests); the files and stdout stream it (write_solution_json).
Json solution_json(const Scenario& scenario, const DemandGameSolution& solution, bool per_user, const Json& metadata);
/// solution_json's document streamed to `out`: the bytes of its dump(2) (no final newline),
/// without the document or its text in memory, however many stages and users it has.
void write_solution_json(std::ostream& out, const Scenario& scenario, const DemandGameSolution& solution,
                         bool per_user, const Json& metadata);

/// The best point's stage games as price.json gives them (t, level 1-based; e, probability,
/// total demand, price, controllable generation).
Json best_stages_json(const std::vector<StageOutcome>& outcomes);

/// `smg price`: metadata, grid (alpha, beta, leader_payoff), best (alpha, beta,
/// leader_payoff, on_grid_edge, …).
Json pricing_json(const Scenario& scenario, const PricingSearchResult& result, const Json& metadata);

// The documents described as calls on a sink (results/json_writer.hpp), shared by solution_json,
// pricing_json and price.json (results/price_files.cpp).

/// An optional number: the number, or null.
template <class Sink>
void describe_optional(Sink& sink, const std::optional<double>& v) {
  if (v)
    sink.value(*v);
  else
    sink.value(Json(nullptr));
}

/// The keys of one stage game's outcome that every result shares (t and level 1-based).
template <class Sink>
void describe_stage_outcome_keys(Sink& sink, const StageOutcome& o) {
  sink.key("t");
  sink.value(o.t + 1);
  sink.key("level");
  sink.value(o.level + 1);
  sink.key("omega");
  sink.value(o.omega);
  sink.key("e");
  sink.value(o.e);
  sink.key("probability");
  sink.value(o.probability);
  sink.key("total_demand");
  sink.value(o.total_demand);
  sink.key("price");
  sink.value(o.price);
  sink.key("controllable");
  sink.value(o.controllable);
}

/// best_stages_json, one stage at a time.
template <class Sink>
void describe_best_stages(Sink& sink, const std::vector<StageOutcome>& outcomes) {
  sink.begin_array();
  for (const StageOutcome& o : outcomes) {
    sink.begin_object();
    describe_stage_outcome_keys(sink, o);
    sink.end_object();
  }
  sink.end_array();
}

/// pricing_json's document described as calls on `sink` (results/json_writer.hpp: JsonWriter
/// streams it, JsonBuilder builds it), under the scenario name `name`, one grid point at a time;
/// `before_grid(sink)` adds the keys that come between "best" and the long "grid" (price.json's
/// comparison, constraints, refinement).
template <class Sink, class BeforeGrid>
void describe_pricing(Sink& sink, const Scenario& scenario, const PricingSearchResult& result, const Json& metadata,
                      const std::string& name, const BeforeGrid& before_grid) {
  sink.begin_object();
  sink.key("metadata");
  sink.value(metadata);
  sink.key("scenario");
  sink.value(name);
  sink.key("users");
  sink.value(scenario.users_count());
  sink.key("solver");
  sink.value(result.solver);
  sink.key("gamma1");
  sink.value(scenario.pricing.gamma1);
  sink.key("gamma2");
  sink.value(scenario.pricing.gamma2);
  const PricingGridPoint& best = result.best();
  sink.key("best");
  sink.begin_object();
  sink.key("alpha");
  sink.value(best.alpha);
  sink.key("beta");
  sink.value(best.beta);
  sink.key("leader_payoff");
  sink.value(best.leader_payoff);
  sink.key("on_grid_edge");
  sink.value(Json(best_on_grid_edge(result).names()));
  if (result.best_solution) {
    sink.key("ne_gap");
    describe_optional(sink, result.best_solution->ne_gap);
    sink.key("selection");
    sink.value(result.best_solution->selection);
    sink.key("stages");
    describe_best_stages(sink, result.best_solution->outcomes);
  }
  sink.end_object();
  before_grid(sink);
  sink.key("grid");
  sink.begin_array();
  for (const PricingGridPoint& p : result.grid) {
    sink.begin_object();
    sink.key("alpha");
    sink.value(p.alpha);
    sink.key("beta");
    sink.value(p.beta);
    sink.key("leader_payoff");
    sink.value(p.leader_payoff);
    if (p.ne_gap) {
      sink.key("ne_gap");
      sink.value(*p.ne_gap);
    }
    sink.end_object();
  }
  sink.end_array();
  sink.end_object();
}

}  // namespace smg
