#include "smg/app/tariff_comparison.hpp"

#include <numeric>

#include <fmt/format.h>

#include "smg/app/price.hpp"
#include "smg/leader/exact_pricing.hpp"
#include "smg/leader/flat_tariff.hpp"
#include "smg/leader/time_of_use_pricing.hpp"

namespace smg::app {
namespace {

/// One tariff's entry from its equilibrium (with profiles: the bills need the demands).
TariffIndicators entry(const Scenario& scenario, std::string tariff, std::string label,
                       const DemandGameSolution& solution) {
  const double values = std::accumulate(solution.values.begin(), solution.values.end(), 0.0);
  TariffIndicators t{std::move(tariff), std::move(label),
                     demand_response_indicators(solution.outcomes, scenario.chain.stages(), scenario.leader, values)};
  t.indicators.bills = group_bills(scenario.users, solution);
  return t;
}

/// The blocks of the best time-of-use tariff: the settings', else the scenario's own, else the default.
std::vector<TariffBlock> comparison_blocks(const Scenario& scenario, const PriceSettings& settings) {
  const int T = scenario.chain.stages();
  if (settings.compare_blocks) return parse_tariff_blocks(*settings.compare_blocks, T, "compare_blocks");
  if (scenario.pricing.family == PriceRuleFamily::TimeOfUse) return scenario.pricing.blocks;
  return default_tariff_blocks(T);
}

/// "stages 1-8 at 1.02, 9-16 at 1.1, 17-24 at 0.95": the blocks and their prices.
std::string blocks_label(const TimeOfUsePricingResult& x) {
  std::string out;
  for (const TimeOfUseBlockOptimum& b : x.blocks)
    out += fmt::format("{}{} {} {:.6g}", out.empty() ? "stages " : ", ", tariff_blocks_text({b.block}),
                       b.attained ? "at" : "just below", b.breakpoint);
  return out;
}

/// The answer of the search: the exact optimum, the refined point or the grid's best point.
const DemandGameSolution& answer(const PriceResult& r) {
  if (r.exact) return r.exact->best_solution;
  if (r.refinement && r.refinement->demand) return *r.refinement->demand;
  SMG_CHECK(r.search.best_solution.has_value(), "the grid's best point is certified with its profile");
  return *r.search.best_solution;
}

}  // namespace

TariffIndicators time_of_use_comparison(const Scenario& scenario, const PriceSettings& settings,
                                        const DemandGameOptions& lower) {
  const TimeOfUsePricingResult tou =
      search_time_of_use_pricing(scenario, comparison_blocks(scenario, settings), lower, "compare_blocks");
  TariffIndicators t = entry(scenario, "time_of_use_best",
                             fmt::format("the time-of-use tariff at its exact optimum ({})", blocks_label(tou)),
                             tou.best_solution);
  TariffOptimum o;
  o.supremum = tou.supremum;
  o.attained = tou.attained;
  o.tie_rule = tou.tie_rule;
  o.price_high = tou.price_high;
  for (const TimeOfUseBlockOptimum& b : tou.blocks) {
    o.blocks.push_back(b.block);
    o.breakpoints.push_back(b.breakpoint);
    o.block_supremum.push_back(b.supremum);
  }
  t.optimum = std::move(o);
  return t;
}

std::vector<TariffIndicators> compare_tariffs(const Scenario& scenario, const PriceSettings& settings,
                                              const PriceResult& result) {
  SMG_CHECK(!result.storage, "the comparison is G2's");
  const int T = scenario.chain.stages();
  const DemandGameSolver solver(scenario);
  DemandGameOptions profiles = result.lower;
  profiles.profiles = true;
  const DemandGameSolution own = solver.solve(scenario.pricing, profiles);
  std::vector<TariffIndicators> out;

  const double p = scenario.baseline_flat_price ? *scenario.baseline_flat_price : revenue_neutral_flat_price(own.outcomes);
  const FlatTariffResponse flat = flat_tariff_response(scenario, p);
  out.push_back({"flat",
                 fmt::format("flat tariff at {:.6g} ({})", p,
                             scenario.baseline_flat_price ? "the scenario's [baseline] flat_price" : "revenue-neutral"),
                 demand_response_indicators(flat.outcomes, T, scenario.leader,
                                            std::accumulate(flat.values.begin(), flat.values.end(), 0.0))});
  out.back().indicators.bills = group_bills(scenario.users, flat, T);
  out.push_back(time_of_use_comparison(scenario, settings, profiles));
  out.push_back(entry(scenario, "scenario", "the scenario's prices (" + scenario.pricing.summary() + ")", own));
  const DemandGameSolution& best = answer(result);
  out.push_back(entry(scenario, "best",
                      fmt::format("the {} ({})",
                                  result.exact        ? "exact optimum"
                                  : result.refinement ? "refined best point"
                                                      : "best grid point",
                                  best.pricing.summary()),
                      best));
  // The per-stage rule at its exact optimum over the same box, for the study rule (G2 with the
  // potential maximiser: what the exact search needs).
  if (scenario.pricing.family == PriceRuleFamily::Study && profiles.solver == DemandSolverKind::Potential) {
    Scenario hourly = scenario;
    hourly.pricing = scenario.pricing.as_per_stage(T);
    const DemandGameSolver hourly_solver(hourly);
    const ExactPricingResult x = search_exact_pricing(hourly, hourly_solver, settings.exact_options(hourly));
    out.push_back(entry(hourly, "per_stage_best",
                        fmt::format("the per-stage rule at its exact optimum over α_t ∈ [{:g}, {:g}], β_t ∈ [{:g}, "
                                    "{:g}]{}",
                                    x.options.alpha_low, x.options.alpha_high, x.options.beta_low,
                                    x.options.beta_high, x.converged ? "" : " (not converged: the box budget ran out)"),
                        x.best_solution));
  }
  return out;
}

}  // namespace smg::app
