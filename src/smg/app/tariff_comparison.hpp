#pragma once
// Tariffs side by side (issue 21 §3): the demand-response indicators (leader/indicators.hpp) and
// each [[users]] group's bill (leader/bills.hpp) of several tariffs for the same users, as
// `smg price --compare` prints them and `smg report` shows its own tariffs. On the demand game G2:
//   flat           the flat tariff: the scenario's [baseline] flat_price, else the revenue-neutral
//                  price of the equilibrium at the scenario's prices (leader/flat_tariff.hpp)
//   scenario       real-time pricing at the scenario's own prices
//   best           the answer of smg price (its grid's best point, its refinement or exact optimum)
//   per_stage_best the per-stage rule (α_t, β_t, one pair per stage: hourly real-time pricing) at its
//                  exact optimum over the same box (docs/model.md 4.7a), when the scenario's rule is
//                  the study's: what a richer price structure is worth against the study rule.

#include <string>
#include <vector>

#include "smg/leader/indicators.hpp"

namespace smg::app {

/// The indicators of one tariff, with the name the result files use for it.
struct TariffIndicators {
  std::string tariff;  ///< "rtp", "rtp_best", "flat", "learned"; in a comparison "flat", "scenario", …
  std::string label;   ///< in words, for tables and legends
  DemandResponseIndicators indicators;
};

struct PriceSettings;
struct PriceResult;

/// The comparison of `result` (smg price on G2 of `scenario` with `settings`): flat, scenario,
/// best and, for the study rule, per_stage_best. Throws smg::Error if the users buy nothing at the
/// scenario's prices (no revenue-neutral flat price) and no [baseline] flat_price is given.
std::vector<TariffIndicators> compare_tariffs(const Scenario& scenario, const PriceSettings& settings,
                                              const PriceResult& result);

}  // namespace smg::app
