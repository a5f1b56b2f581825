#include "smg/leader/grid_edge.hpp"

#include <fmt/format.h>

namespace smg {

std::vector<std::string> PricingGridEdge::names() const {
  std::vector<std::string> out;
  if (alpha_low) out.emplace_back("alpha_min");
  if (alpha_high) out.emplace_back("alpha_max");
  if (beta_low) out.emplace_back("beta_min");
  if (beta_high) out.emplace_back("beta_max");
  return out;
}

std::string PricingGridEdge::describe() const {
  std::vector<std::string> parts;
  if (alpha_low) parts.push_back(fmt::format("the smallest α ({:g})", alpha));
  if (alpha_high) parts.push_back(fmt::format("the largest α ({:g})", alpha));
  if (beta_low) parts.push_back(fmt::format("the smallest β ({:g})", beta));
  if (beta_high) parts.push_back(fmt::format("the largest β ({:g})", beta));
  std::string out;
  for (std::size_t k = 0; k < parts.size(); ++k)
    out += (k == 0 ? "" : k + 1 == parts.size() ? " and " : ", ") + parts[k];
  return out;
}

}  // namespace smg
