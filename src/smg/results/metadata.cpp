#include "smg/results/metadata.hpp"

#include "smg/util/sha256.hpp"
#include "smg/version.hpp"

namespace smg {
namespace {

Json text_or_null(const std::string& s) { return s.empty() ? Json(nullptr) : Json(s); }

Json evaluation_options_json(const EvaluationOptions& o) {
  return Json{{"method", to_string(o.method)},      {"node_limit", o.node_limit},   {"samples", o.samples},
              {"relative_error", o.relative_error}, {"max_samples", o.max_samples}, {"monte_carlo_seed", o.seed}};
}

/// The NashConv bound's options (only when there is a bound: other runs keep their bytes).
Json bound_options_json(const RelaxationBoundOptions& o) {
  return Json{{"kind", kNashConvBounds.name(NashConvBound::InformationRelaxation)},
              {"samples", o.samples},
              {"penalty", kRelaxationPenalties.name(o.penalty)},
              {"seed", o.seed}};
}

/// The storage game's solver and its options (smg learn, and smg price on the storage game).
Json learning_options_json(StorageAlgorithm algorithm, const FictitiousPlayOptions& o, const MirrorDescentOptions& omd,
                           const NoRegretOptions& cce = {}) {
  Json j{{"algorithm", kStorageAlgorithms.name(algorithm)},
         {"iterations", o.iterations},
         {"seed", o.seed},
         {"variant", to_string(o.variant)},
         {"averaging", to_string(o.averaging)},
         {"checkpoint_every", o.checkpoint_every},
         {"policy_step_exponent", o.policy_step_exponent},
         {"belief_step_exponent", o.belief_step_exponent},
         {"nashconv", o.nashconv ? to_string(o.nashconv_options.best_response) : std::string("none")},
         {"nashconv_node_limit", o.nashconv_options.node_limit}};
  if (o.time_limit > 0) j["time_limit"] = o.time_limit;  // only when set: other runs keep their bytes
  if (algorithm == StorageAlgorithm::MirrorDescent) j["omd_learning_rate"] = omd.learning_rate;
  // Only for cce: other runs keep their bytes (their certificate is NashConv).
  if (algorithm == StorageAlgorithm::NoRegret) {
    j["certificate"] = kCceGapCertificate;
    j["cce_averaging"] = kCceAveragings.name(cce.averaging);
  }
  return j;
}

}  // namespace

// The version without the git revision (smg --version has it): results of the same version,
// input and options have the same bytes whatever commit built smg.
Json metadata_json(const Scenario& scenario, Json options) {
  return Json{{"smg_version", version()},
              {"scenario_file", text_or_null(scenario.source)},
              {"scenario_sha256", text_or_null(scenario.source_sha256)},
              {"units",
               {{"energy", text_or_null(scenario.units.energy)},
                {"money", text_or_null(scenario.units.money)},
                {"stage_length", text_or_null(scenario.units.stage_length)}}},
              {"options", std::move(options)}};
}

Json version_metadata() { return Json{{"smg_version", version()}}; }

Json lower_level_options_json(const DemandGameOptions& o) {
  if (o.solver == DemandSolverKind::Potential) return Json{{"solver", "potential"}};
  return Json{{"solver", "fip"},
              {"seed", o.fip.seed},
              {"tolerance", o.fip.tolerance},
              {"max_iterations", o.fip.max_iterations}};
}

Json solve_metadata(const Scenario& scenario, const app::SolveResult& result) {
  return metadata_json(scenario, lower_level_options_json(result.options));
}

Json storage_pricing_options_json(const StoragePricingOptions& o) {
  Json options{{"learning", learning_options_json(o.algorithm, o.learning, o.mirror_descent, o.no_regret)}};
  options["learning"]["nashconv_tolerance"] = o.learning.nashconv_tolerance.value_or(0);
  options["learning"]["warm_start"] = o.warm_start;
  options["learning"]["warm_step_offset"] = o.warm_step_offset;
  options["evaluation"] = evaluation_options_json(o.evaluation);
  return options;
}

Json price_metadata(const Scenario& scenario, const app::PriceResult& result) {
  Json options{{"alpha", result.grid.alpha}, {"beta", result.grid.beta}};
  if (result.storage) {
    options.update(storage_pricing_options_json(result.storage->options));
    // Only when the answer was bounded: other runs keep their bytes.
    if (result.bound_options) options["bound"] = bound_options_json(*result.bound_options);
  } else {
    options.update(lower_level_options_json(result.lower));
  }
  if (result.refinement) {
    const RefinementOptions& r = result.refinement->options;
    Json bounds = Json::object();
    for (const auto& [name, range] : {std::pair{"alpha", &r.alpha}, std::pair{"beta", &r.beta},
                                      std::pair{"gamma1", &r.gamma1}, std::pair{"gamma2", &r.gamma2}})
      if (*range) bounds[name] = Json::array({(*range)->low, (*range)->high});
    options["refine"] = Json{{"method", to_string(r.method)},
                             {"bounds", std::move(bounds)},
                             {"max_evaluations", r.max_evaluations},
                             {"relative_tolerance", r.relative_tolerance}};
    // Only when set, so that the other refinements' bytes stay the same.
    if (result.refinement->search.start.family == PriceRuleFamily::PerStage) options["refine"]["per_stage"] = true;
  }
  if (result.exact) {
    const ExactPricingOptions& x = result.exact->options;
    options.erase("alpha");
    options.erase("beta");
    options["search"] = "exact";
    options["exact"] = Json{{"alpha_bounds", Json::array({x.alpha_low, x.alpha_high})},
                            {"beta_bounds", Json::array({x.beta_low, x.beta_high})},
                            {"tolerance", x.tolerance},
                            {"max_boxes", x.max_boxes}};
  }
  if (result.without_storage) options["without_storage"] = true;
  if (result.constraints.any()) {
    Json given = Json::object();
    for (const auto& [field, v] : result.constraints.given()) given[field] = v;
    options["constraints"] = std::move(given);
  }
  return metadata_json(scenario, std::move(options));
}

Json learn_metadata(const Scenario& scenario, const app::LearnResult& result) {
  Json options = learning_options_json(result.algorithm, result.options, result.omd_options, result.cce_options);
  options["track_users"] = result.track_users ? Json(*result.track_users) : Json("auto");
  options["evaluation"] = evaluation_options_json(result.evaluation_options);
  if (result.bound_options) options["bound"] = bound_options_json(*result.bound_options);
  return metadata_json(scenario, std::move(options));
}

Json evaluate_metadata(const Scenario& scenario, const app::EvaluateResult& result,
                       const std::filesystem::path& policy_file) {
  Json options{{"policy_file", policy_file.string()}, {"policy_sha256", file_sha256(policy_file)}};
  options.update(evaluation_options_json(result.options));
  options["nashconv"] = result.nashconv_options ? to_string(result.nashconv_options->best_response) : "none";
  if (result.nashconv_options) options["nashconv_node_limit"] = result.nashconv_options->node_limit;
  if (result.bound_options) options["bound"] = bound_options_json(*result.bound_options);
  return metadata_json(scenario, std::move(options));
}

Json demand_response_metadata(const Scenario& scenario, const app::ReportResults& results) {
  Json options{
      {"alpha", scenario.pricing.alpha}, {"beta", scenario.pricing.beta}, {"lower", {{"solver", "potential"}}}};
  if (results.demand_response) {
    options["flat_price"] = results.demand_response->flat_price;
    options["flat_price_rule"] = results.demand_response->flat_price_given ? "scenario" : "revenue-neutral";
  }
  if (results.pricing)
    options["grid"] = Json{{"alpha", results.pricing->grid.alpha}, {"beta", results.pricing->grid.beta}};
  if (results.learning) options["learn"] = learn_metadata(scenario, *results.learning)["options"];
  return metadata_json(scenario, std::move(options));
}

Json chain_metadata(const std::filesystem::path& series_file, const std::string& time_column,
                    const std::string& value_column, const app::ChainEstimateSettings& s) {
  auto optional = [](const auto& v) { return v ? Json(*v) : Json(nullptr); };
  Json options{{"time_column", time_column},
               {"value_column", value_column},
               {"layout", s.layout},
               {"from", optional(s.from)},
               {"to", optional(s.to)},
               {"days", optional(s.days)},
               {"scale", s.scale},
               {"levels", optional(s.levels)},
               {"auto_levels", optional(s.auto_levels)},
               {"round_levels", s.round_levels},
               {"per_stage", s.per_stage},
               {"nonnegative", s.nonnegative},
               {"smoothing", optional(s.smoothing)},
               {"initial", s.initial},
               {"incomplete", s.incomplete},
               {"empty_rows", s.empty_rows}};
  return Json{{"smg_version", version()},
              {"series_file", series_file.string()},
              {"series_sha256", file_sha256(series_file)},
              {"options", std::move(options)}};
}

}  // namespace smg
