#pragma once
// The leader's pricing search (docs/model.md 4.7, source Algorithm 3): for every (α, β) of a grid
// (γ1, γ2 fixed) solve the lower level, compute U exactly from the reach probabilities,
// keep the best. The whole grid is the leader-payoff heat map.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/leader/grid_edge.hpp"
#include "smg/leader/tariff_constraints.hpp"

namespace smg {

struct PricingGridPoint {
  double alpha = 0, beta = 0;
  double leader_payoff = 0;
  std::optional<double> ne_gap;                 ///< the NE gap of the point's solved profile (every point of G2's grid)
  std::optional<bool> feasible = std::nullopt;  ///< with constraints: whether every one holds at the point
};

struct PricingSearchOptions {
  /// Lower-level solver. With the potential maximiser the grid is solved for totals only
  /// (U needs nothing else) and each point's NE gap (DemandGameOptions::certificate, set by the
  /// search); FIP always builds profiles.
  DemandGameOptions lower;
  /// Re-solve the best point with full profiles so that it carries its NE-gap certificate.
  /// Default true.
  bool certify_best = true;
  /// Called after each grid point with (points done, points in all, the best point so far).
  /// Default: none.
  std::function<void(std::size_t, std::size_t, const PricingGridPoint&)> progress;
  /// The regulator's constraints (leader/tariff_constraints.hpp); the best point is the best
  /// feasible one. Default: none.
  TariffConstraints constraints;
  /// Each group's bill under the flat tariff, for constraints.bill_increase_max.
  std::vector<GroupBill> flat_bills;
};

struct PricingSearchResult {
  std::vector<PricingGridPoint> grid;               ///< α-major: index = ia·|β| + ib
  std::size_t best_index = 0;                       ///< highest U (of the feasible points); ties to the first in grid order
  std::optional<DemandGameSolution> best_solution;  ///< with profiles if certify_best
  std::string solver;
  double seconds = 0;
  /// With constraints: each one at the best point, the highest U of all points and the
  /// constraints that point breaks (those that bind: without them the answer would be it).
  std::vector<ConstraintCheck> best_checks;
  std::optional<std::size_t> unconstrained_best_index;
  std::vector<std::string> binding;

  const PricingGridPoint& best() const { return grid[best_index]; }
};

/// Where the best point lies on the grid (leader/grid_edge.hpp).
PricingGridEdge best_on_grid_edge(const PricingSearchResult& result);

/// Throws smg::Error if the scenario has no leader costs or an axis of the grid is empty (both
/// pricing searches, G2 and G1).
void require_pricing_inputs(const Scenario& scenario, const PricingGrid& grid);

/// Throws smg::Error if the scenario has no leader costs or a grid value is invalid, and
/// ("constraints") if no grid point satisfies the constraints, naming the nearest miss.
PricingSearchResult search_pricing(const Scenario& scenario, const DemandGameSolver& solver, const PricingGrid& grid,
                                   const PricingSearchOptions& options);

}  // namespace smg
