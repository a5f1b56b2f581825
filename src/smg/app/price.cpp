#include "smg/app/price.hpp"

#include <cmath>

#include "smg/model/error.hpp"

namespace smg::app {

void PriceSettings::validate() const {
  for (const auto& [field, values] : {std::pair{"alpha", &alpha}, std::pair{"beta", &beta}}) {
    if (!*values) continue;
    if ((*values)->empty()) throw SettingsError(field, "is empty; give at least one value");
    for (double v : **values)
      if (!(std::isfinite(v) && v > 0))
        throw SettingsError(field, fmt::format("value {} is not allowed, prices need alpha, beta > 0", v));
  }
  lower.validate();
}

PricingGrid PriceSettings::grid(const Scenario& scenario) const {
  // Each axis: the settings, else the scenario's grid, else its single pricing value.
  PricingGrid g;
  g.alpha = alpha ? *alpha : scenario.grid ? scenario.grid->alpha : std::vector<double>{scenario.pricing.alpha};
  g.beta = beta ? *beta : scenario.grid ? scenario.grid->beta : std::vector<double>{scenario.pricing.beta};
  return g;
}

PriceResult price(const Scenario& scenario, const PriceSettings& settings, const ProgressCallback& progress) {
  settings.validate();
  require_demand_game(scenario);
  if (!scenario.leader)
    throw Error(
        fmt::format("{}{}leader: is missing; pricing needs the leader's costs ([leader] unit_cost, penalty, "
                    "target)",
                    scenario.source, scenario.source.empty() ? "" : ": "));
  PriceResult result;
  result.grid = settings.grid(scenario);
  PricingSearchOptions options;
  options.lower = settings.lower.options(scenario);
  result.lower = options.lower;
  if (progress)
    options.progress = [&progress](std::size_t done, std::size_t total) {
      progress({"pricing grid point", static_cast<std::int64_t>(done), static_cast<std::int64_t>(total), {}});
    };
  const DemandGameSolver solver(scenario);
  result.search = search_pricing(scenario, solver, result.grid, options);
  return result;
}

}  // namespace smg::app
