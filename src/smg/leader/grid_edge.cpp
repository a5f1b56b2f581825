#include "smg/leader/grid_edge.hpp"

#include <algorithm>
#include <vector>

#include "smg/model/error.hpp"

namespace smg {

std::string GridEdge::describe() const {
  std::vector<std::string> sides;
  if (alpha_low) sides.push_back("the smallest alpha");
  if (alpha_high) sides.push_back("the largest alpha");
  if (beta_low) sides.push_back("the smallest beta");
  if (beta_high) sides.push_back("the largest beta");
  if (sides.empty()) return "";
  std::string out = sides.front();
  for (std::size_t k = 1; k < sides.size(); ++k) out += (k + 1 == sides.size() ? " and " : ", ") + sides[k];
  return out + " of the grid";
}

GridEdge grid_edge(const PricingGrid& grid, std::size_t index) {
  SMG_CHECK_LT(index, grid.alpha.size() * grid.beta.size());
  auto sides = [](const std::vector<double>& axis, double v, bool& low, bool& high) {
    if (axis.size() < 2) return;
    const auto [lo, hi] = std::minmax_element(axis.begin(), axis.end());
    low = v == *lo;
    high = v == *hi;
  };
  GridEdge e;
  sides(grid.alpha, grid.alpha[index / grid.beta.size()], e.alpha_low, e.alpha_high);
  sides(grid.beta, grid.beta[index % grid.beta.size()], e.beta_low, e.beta_high);
  return e;
}

}  // namespace smg
