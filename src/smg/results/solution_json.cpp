#include "smg/results/solution_json.hpp"

namespace smg {
namespace {

Json optional_number(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }


/// One stage game's outcome, the keys every result shares (t and level 1-based).
Json stage_outcome_json(const StageOutcome& o) {
  return Json{{"t", o.t + 1},
              {"level", o.level + 1},
              {"omega", o.omega},
              {"e", o.e},
              {"probability", o.probability},
              {"total_demand", o.total_demand},
              {"price", o.price},
              {"controllable", o.controllable}};
}

}  // namespace

Json pricing_rule_json(const PricingRule& p) {
  switch (p.family) {
    case PriceRuleFamily::Study:
      break;
    case PriceRuleFamily::PerStage: {
      Json j{{"rule", "per-stage"}, {"alpha", p.stage_alpha}, {"beta", p.stage_beta}};
      j["gamma1"] = p.stage_gamma1.empty() ? Json(p.gamma1) : Json(p.stage_gamma1);
      j["gamma2"] = p.stage_gamma2.empty() ? Json(p.gamma2) : Json(p.stage_gamma2);
      return j;
    }
    case PriceRuleFamily::TimeOfUse: {
      Json blocks = Json::array();
      for (const TariffBlock& b : p.blocks) blocks.push_back(Json::array({b.first_stage, b.last_stage, b.price}));
      return Json{{"rule", "time-of-use"}, {"blocks", std::move(blocks)}};
    }
    case PriceRuleFamily::AffineTable:
      return Json{{"rule", "affine-table"}, {"a", p.table_a}, {"b", p.table_b}};
    case PriceRuleFamily::TwoTier:
      return Json{{"rule", "two-tier"},        {"alpha", p.alpha},   {"beta", p.beta},
                  {"gamma1", p.gamma1},        {"gamma2", p.gamma2}, {"threshold", p.threshold},
                  {"alpha_high", p.alpha_high}};
  }
  // The study rule's object is unchanged (no "rule" key), so that its bytes stay the same.
  return Json{{"alpha", p.alpha}, {"beta", p.beta}, {"gamma1", p.gamma1}, {"gamma2", p.gamma2}};
}

Json solution_json(const Scenario& scenario, const DemandGameSolution& solution, bool per_user, const Json& metadata) {
  Json doc;
  doc["metadata"] = metadata;
  doc["scenario"] = scenario.name;
  doc["users"] = solution.users;
  doc["pricing"] = pricing_rule_json(solution.pricing);
  doc["solver"] = solution.solver;
  doc["selection"] = solution.selection;
  doc["ne_gap"] = optional_number(solution.ne_gap);
  doc["leader_payoff"] = optional_number(solution.leader_payoff);
  doc["expected_potential"] = optional_number(solution.expected_potential);
  if (solution.fip) {
    const FipTrace& f = *solution.fip;
    doc["fip"] = Json{{"iterations", f.iterations},
                      {"converged", f.converged},
                      {"final_max_delta_v", f.max_delta_v.empty() ? 0.0 : f.max_delta_v.back()}};
  }
  if (solution.storage_nashconv)
    doc["storage_nashconv"] = Json{{"sum_over_users", solution.storage_nashconv->sum_over_users},
                                   {"mean_per_user", solution.storage_nashconv->mean_per_user},
                                   {"method", solution.storage_nashconv->method}};
  Json stages = Json::array();
  for (const StageOutcome& o : solution.outcomes) {
    Json s = stage_outcome_json(o);
    s["potential"] = optional_number(o.potential);
    s["ne_gap"] = optional_number(o.ne_gap);
    if (per_user && solution.has_profiles()) {
      Json d = Json::array();
      const int s_index = o.t * solution.levels + o.level;
      for (std::size_t i = 0; i < solution.users; ++i) d.push_back(solution.demand(s_index, i));
      s["demands"] = std::move(d);
    }
    stages.push_back(std::move(s));
  }
  doc["stages"] = std::move(stages);
  if (per_user && !solution.values.empty())
    doc["values"] = std::vector<double>(solution.values.begin(), solution.values.end());
  return doc;
}

Json best_stages_json(const std::vector<StageOutcome>& outcomes) {
  Json stages = Json::array();
  for (const StageOutcome& o : outcomes) stages.push_back(stage_outcome_json(o));
  return stages;
}

Json pricing_json(const Scenario& scenario, const PricingSearchResult& result, const Json& metadata) {
  Json doc;
  doc["metadata"] = metadata;
  doc["scenario"] = scenario.name;
  doc["users"] = scenario.users_count();
  doc["solver"] = result.solver;
  doc["gamma1"] = scenario.pricing.gamma1;
  doc["gamma2"] = scenario.pricing.gamma2;
  Json grid = Json::array();
  for (const PricingGridPoint& p : result.grid) {
    Json g{{"alpha", p.alpha}, {"beta", p.beta}, {"leader_payoff", p.leader_payoff}};
    if (p.ne_gap) g["ne_gap"] = *p.ne_gap;
    grid.push_back(std::move(g));
  }
  const PricingGridPoint& best = result.best();
  Json b{{"alpha", best.alpha},
         {"beta", best.beta},
         {"leader_payoff", best.leader_payoff},
         {"on_grid_edge", best_on_grid_edge(result).names()}};
  if (result.best_solution) {
    b["ne_gap"] = optional_number(result.best_solution->ne_gap);
    b["selection"] = result.best_solution->selection;
    b["stages"] = best_stages_json(result.best_solution->outcomes);
  }
  doc["best"] = std::move(b);
  doc["grid"] = std::move(grid);
  return doc;
}

}  // namespace smg
