#include "smg/results/solution_json.hpp"

#include "smg/results/json_writer.hpp"

namespace smg {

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

namespace {

/// solution_json's document as calls on `sink` (results/json_writer.hpp), one stage at a time.
template <class Sink>
void describe_solution(Sink& sink, const Scenario& scenario, const DemandGameSolution& solution, bool per_user,
                       const Json& metadata) {
  sink.begin_object();
  sink.key("metadata");
  sink.value(metadata);
  sink.key("scenario");
  sink.value(scenario.name);
  sink.key("users");
  sink.value(solution.users);
  sink.key("pricing");
  sink.value(pricing_rule_json(solution.pricing));
  sink.key("solver");
  sink.value(solution.solver);
  sink.key("selection");
  sink.value(solution.selection);
  sink.key("ne_gap");
  describe_optional(sink, solution.ne_gap);
  sink.key("leader_payoff");
  describe_optional(sink, solution.leader_payoff);
  sink.key("expected_potential");
  describe_optional(sink, solution.expected_potential);
  if (solution.fip) {
    const FipTrace& f = *solution.fip;
    sink.key("fip");
    sink.value(Json{{"iterations", f.iterations},
                    {"converged", f.converged},
                    {"final_max_delta_v", f.max_delta_v.empty() ? 0.0 : f.max_delta_v.back()}});
  }
  if (solution.storage_nashconv) {
    sink.key("storage_nashconv");
    sink.value(Json{{"sum_over_users", solution.storage_nashconv->sum_over_users},
                    {"mean_per_user", solution.storage_nashconv->mean_per_user},
                    {"method", solution.storage_nashconv->method}});
  }
  const bool demands = per_user && solution.has_profiles();
  sink.key("stages");
  sink.begin_array();
  for (const StageOutcome& o : solution.outcomes) {
    sink.begin_object();
    describe_stage_outcome_keys(sink, o);
    sink.key("potential");
    describe_optional(sink, o.potential);
    sink.key("ne_gap");
    describe_optional(sink, o.ne_gap);
    if (demands) {
      sink.key("demands");
      sink.begin_array();
      const int s_index = o.t * solution.levels + o.level;
      for (std::size_t i = 0; i < solution.users; ++i) sink.value(solution.demand(s_index, i));
      sink.end_array();
    }
    sink.end_object();
  }
  sink.end_array();
  if (per_user && !solution.values.empty()) {
    sink.key("values");
    json_array(sink, solution.values);
  }
  sink.end_object();
}

}  // namespace

Json solution_json(const Scenario& scenario, const DemandGameSolution& solution, bool per_user, const Json& metadata) {
  JsonBuilder doc;
  describe_solution(doc, scenario, solution, per_user, metadata);
  return std::move(doc.result());
}

void write_solution_json(std::ostream& out, const Scenario& scenario, const DemandGameSolution& solution,
                         bool per_user, const Json& metadata) {
  JsonWriter writer(out, 2);
  describe_solution(writer, scenario, solution, per_user, metadata);
}

Json best_stages_json(const std::vector<StageOutcome>& outcomes) {
  JsonBuilder stages;
  describe_best_stages(stages, outcomes);
  return std::move(stages.result());
}

Json pricing_json(const Scenario& scenario, const PricingSearchResult& result, const Json& metadata) {
  JsonBuilder doc;
  describe_pricing(doc, scenario, result, metadata, scenario.name, [](JsonBuilder&) {});
  return std::move(doc.result());
}

}  // namespace smg
