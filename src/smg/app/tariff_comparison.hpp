#pragma once
// Tariffs side by side (issue 21 §3): the demand-response indicators (leader/indicators.hpp) and
// each [[users]] group's bill (leader/bills.hpp) of several tariffs for the same users, as
// `smg price --compare` prints them and `smg report` shows its own tariffs. On the demand game G2:
//   flat           the flat tariff: the scenario's [baseline] flat_price, else the revenue-neutral
//                  price of the equilibrium at the scenario's prices (leader/flat_tariff.hpp)
//   time_of_use_best  the time-of-use tariff (one flat price per block of stages) at its exact optimum
//                  (docs/model.md 4.7b) on the settings' compare_blocks, else the scenario's own blocks
//                  (rule = "time-of-use"), else the horizon cut in three (night, day, evening)
//   scenario       real-time pricing at the scenario's own prices
//   best           the answer of smg price (its grid's best point, its refinement or exact optimum)
//   per_stage_best the per-stage rule (α_t, β_t, one pair per stage: hourly real-time pricing) at its
//                  exact optimum over the same box (docs/model.md 4.7a), when the scenario's rule is
//                  the study's: what a richer price structure is worth against the study rule.

#include <optional>
#include <string>
#include <vector>

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/leader/indicators.hpp"
#include "smg/model/pricing_rule.hpp"

namespace smg::app {

/// An exact optimum's evidence beside its indicators (time_of_use_best: docs/model.md 4.7b).
struct TariffOptimum {
  double supremum = 0;                 ///< sup of U over the box
  bool attained = false;               ///< the tariff's U is the supremum
  std::string tie_rule;                ///< the tie rule assumed
  std::vector<TariffBlock> blocks;     ///< time-of-use: the blocks and the prices reported
  std::vector<double> breakpoints;     ///< per block: the price its supremum is approached at (= price if attained)
  std::vector<double> block_supremum;  ///< per block: sup U_b
  double price_high = 0;               ///< the box of each price: [0, price_high]
};

/// The indicators of one tariff, with the name the result files use for it.
struct TariffIndicators {
  std::string tariff;  ///< "rtp", "rtp_best", "flat", "learned"; in a comparison "flat", "scenario", …
  std::string label;   ///< in words, for tables and legends
  DemandResponseIndicators indicators;
  std::optional<TariffOptimum> optimum = std::nullopt;  ///< an exact optimum's supremum and tie rule
};

struct PriceSettings;
struct PriceResult;

/// The comparison of `result` (smg price on G2 of `scenario` with `settings`): flat,
/// time_of_use_best, scenario, best and, for the study rule, per_stage_best. Throws smg::Error if the users buy nothing at the
/// scenario's prices (no revenue-neutral flat price) and no [baseline] flat_price is given;
/// SettingsError naming compare_blocks if those blocks do not fit the scenario's stages.
/// The entry time_of_use_best alone: the best time-of-use tariff on G2 of `scenario` (blocks as
/// above), the users' answers solved with `lower`. Throws as search_time_of_use_pricing.
TariffIndicators time_of_use_comparison(const Scenario& scenario, const PriceSettings& settings,
                                        const DemandGameOptions& lower);

std::vector<TariffIndicators> compare_tariffs(const Scenario& scenario, const PriceSettings& settings,
                                              const PriceResult& result);

}  // namespace smg::app
