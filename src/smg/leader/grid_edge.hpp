#pragma once
// Whether the best point of a pricing grid lies on the grid's edge: there the leader's optimum
// may lie beyond the grid, and a wider grid (or a refinement with wider bounds) may do better.

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "smg/util/error.hpp"

namespace smg {

/// Which edges of the grid a point lies on: the smallest or largest α (β) of an axis with
/// more than one value (an axis of one value is fixed, not searched).
struct PricingGridEdge {
  bool alpha_low = false, alpha_high = false, beta_low = false, beta_high = false;
  double alpha = 0, beta = 0;  ///< the point

  bool any() const { return alpha_low || alpha_high || beta_low || beta_high; }
  /// "alpha_min", "alpha_max", "beta_min", "beta_max", those that hold, in this order.
  std::vector<std::string> names() const;
  /// In words, e.g. "the largest α (21) and the smallest β (19)"; "" when none.
  std::string describe() const;
};

/// The edges on which point `index` of a grid's points (anything with `alpha` and `beta`:
/// the demand game's and the storage game's grid points) lies.
template <class Point>
PricingGridEdge grid_edge(const std::vector<Point>& points, std::size_t index) {
  SMG_CHECK_LT(index, points.size());
  PricingGridEdge edge;
  edge.alpha = points[index].alpha;
  edge.beta = points[index].beta;
  const auto [alo, ahi] =
      std::minmax_element(points.begin(), points.end(), [](const auto& x, const auto& y) { return x.alpha < y.alpha; });
  const auto [blo, bhi] =
      std::minmax_element(points.begin(), points.end(), [](const auto& x, const auto& y) { return x.beta < y.beta; });
  if (alo->alpha < ahi->alpha) {
    edge.alpha_low = edge.alpha == alo->alpha;
    edge.alpha_high = edge.alpha == ahi->alpha;
  }
  if (blo->beta < bhi->beta) {
    edge.beta_low = edge.beta == blo->beta;
    edge.beta_high = edge.beta == bhi->beta;
  }
  return edge;
}

}  // namespace smg
