#pragma once
// smg price: the leader's best (α, β) on a grid (docs/model.md 4.7), each point's lower level solved
// exactly, the best point re-solved with profiles so that it carries its NE-gap certificate.

#include <optional>
#include <vector>

#include "smg/app/progress.hpp"
#include "smg/app/solve.hpp"
#include "smg/leader/pricing_search.hpp"

namespace smg::app {

struct PriceSettings {
  /// The axes of the grid; unset: the scenario's [pricing.grid], else its single α (β).
  std::optional<std::vector<double>> alpha, beta;
  LowerLevelSettings lower;

  /// Throws SettingsError naming "alpha", "beta" (empty, or a value ≤ 0 or not finite) or a
  /// lower-level field.
  void validate() const;
  /// The grid these settings give on `scenario`.
  PricingGrid grid(const Scenario& scenario) const;
};

struct PriceResult {
  PricingGrid grid;
  PricingSearchResult search;
  DemandGameOptions lower;  ///< the lower level's options, resolved
};

/// Throws smg::Error naming the scenario's file if G2 does not apply or the scenario has no
/// leader costs.
PriceResult price(const Scenario& scenario, const PriceSettings& settings = {}, const ProgressCallback& progress = {});

}  // namespace smg::app
