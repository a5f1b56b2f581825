#include "smg/leader/grid_edge.hpp"

#include <gtest/gtest.h>

#include "smg/leader/pricing_search.hpp"

namespace smg {
namespace {

/// The points of an α-major grid over `alpha` × `beta`.
std::vector<PricingGridPoint> points(const std::vector<double>& alpha, const std::vector<double>& beta) {
  std::vector<PricingGridPoint> out;
  for (double a : alpha)
    for (double b : beta) out.push_back({a, b, 0, {}});
  return out;
}

TEST(GridEdge, NamesTheSidesOfTheGridThePointLiesOn) {
  const std::vector<PricingGridPoint> grid = points({3, 1, 2}, {5, 6});  // axes in any order
  PricingGridEdge e = grid_edge(grid, 0);                                // α = 3 (largest), β = 5 (smallest)
  EXPECT_TRUE(e.alpha_high);
  EXPECT_FALSE(e.alpha_low);
  EXPECT_TRUE(e.beta_low);
  EXPECT_FALSE(e.beta_high);
  EXPECT_EQ(e.names(), (std::vector<std::string>{"alpha_max", "beta_min"}));
  EXPECT_EQ(e.describe(), "the largest α (3) and the smallest β (5)");
  e = grid_edge(grid, 5);  // α = 2 (inside), β = 6 (largest)
  EXPECT_FALSE(e.alpha_low || e.alpha_high);
  EXPECT_TRUE(e.beta_high);
  EXPECT_EQ(e.names(), (std::vector<std::string>{"beta_max"}));
  const std::vector<PricingGridPoint> three = points({1, 2, 3}, {1, 2, 3});
  EXPECT_FALSE(grid_edge(three, 4).any());
  EXPECT_EQ(grid_edge(three, 4).describe(), "");
  EXPECT_TRUE(grid_edge(three, 4).names().empty());
  // An axis of one value has no sides; a corner lies on two.
  EXPECT_FALSE(grid_edge(points({1}, {1, 2, 3}), 1).any());
  EXPECT_EQ(grid_edge(three, 8).names(), (std::vector<std::string>{"alpha_max", "beta_max"}));
  EXPECT_THROW(grid_edge(three, 9), InternalError);
}

}  // namespace
}  // namespace smg
