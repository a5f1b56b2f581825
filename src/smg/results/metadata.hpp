#pragma once
// The metadata block that every JSON result carries (docs/output-format.md), so that a result
// file says what produced it:
//   "metadata": {"smg_version": "0.1.0 (git 1a2b3c4d5e6f)", "scenario_file": "…",
//                "scenario_sha256": "…", "units": {"energy", "money", "stage_length"},
//                "options": {every option and seed that changed the result, resolved}}
// A scenario built in code has no file: its file and SHA-256 are null; a unit not named in
// the scenario's [units] is null ("units of the scenario").

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "smg/app/chain_estimate.hpp"
#include "smg/app/evaluate.hpp"
#include "smg/app/learn.hpp"
#include "smg/app/price.hpp"
#include "smg/app/report.hpp"
#include "smg/app/solve.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

using Json = nlohmann::ordered_json;

/// The block for a result of `scenario` produced with `options`.
Json metadata_json(const Scenario& scenario, Json options);
/// Only {"smg_version"}: for a result whose inputs and options are not known where it is written.
Json version_metadata();

/// The lower level's options: the solver and, for FIP, its seed, tolerance and iteration limit.
Json lower_level_options_json(const DemandGameOptions& options);

Json solve_metadata(const Scenario& scenario, const app::SolveResult& result);
/// The grid's axes and the lower level.
Json price_metadata(const Scenario& scenario, const app::PriceResult& result);
/// The options of a pricing search on the storage game ({"learning": …, "evaluation": …}), as
/// price_metadata records them.
Json storage_pricing_options_json(const StoragePricingOptions& options);
/// FP's options (seed, iterations, variant, checkpoints, steps, NashConv, tracked users) and the
/// evaluation's (node limit, Monte Carlo samples and seed).
Json learn_metadata(const Scenario& scenario, const app::LearnResult& result);
/// The evaluation's options and the policy file with its SHA-256.
Json evaluate_metadata(const Scenario& scenario, const app::EvaluateResult& result,
                       const std::filesystem::path& policy_file);
/// The report's demand-response files: the flat price and its rule, the scenario's prices,
/// the grid, and FP + MDP's options when a learned policy is among the tariffs.
Json demand_response_metadata(const Scenario& scenario, const app::ReportResults& results);
/// `smg chain estimate`: no scenario; the series file and its SHA-256, the columns read and
/// the estimation settings.
Json chain_metadata(const std::filesystem::path& series_file, const std::string& time_column,
                    const std::string& value_column, const app::ChainEstimateSettings& settings);

}  // namespace smg
