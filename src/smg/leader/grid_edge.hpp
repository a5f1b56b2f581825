#pragma once
// Whether the best point of a pricing grid lies on the grid's edge: then the leader's optimum
// may lie outside the grid, and a wider grid (or a refinement with wider bounds) may do better.

#include <cstddef>
#include <string>

#include "smg/model/scenario.hpp"

namespace smg {

/// On which sides of the grid a point lies. Only axes with at least two values have sides.
struct GridEdge {
  bool alpha_low = false, alpha_high = false, beta_low = false, beta_high = false;

  bool any() const { return alpha_low || alpha_high || beta_low || beta_high; }
  /// "" when inside, else e.g. "the largest alpha and the smallest beta of the grid".
  std::string describe() const;
};

/// The sides of `grid` on which point `index` (α-major: ia·|β| + ib) lies; a side is the
/// smallest or largest value of an axis (axes may be listed in any order).
GridEdge grid_edge(const PricingGrid& grid, std::size_t index);

}  // namespace smg
