#include "smg/leader/pricing_search.hpp"

#include <algorithm>
#include <chrono>

#include "smg/leader/leader_payoff.hpp"
#include "smg/model/error.hpp"

namespace smg {

PricingSearchResult search_pricing(const Scenario& scenario, const DemandGameSolver& solver, const PricingGrid& grid,
                                   const PricingSearchOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (!scenario.leader)
    throw Error("leader",
                "is missing; the pricing search needs the leader's costs ([leader] unit_cost, penalty, target)");
  if (grid.alpha.empty()) throw Error("pricing.grid.alpha", "is empty, must list at least one α");
  if (grid.beta.empty()) throw Error("pricing.grid.beta", "is empty, must list at least one β");

  DemandGameOptions lower = options.lower;
  lower.profiles = lower.solver == DemandSolverKind::Fip;
  const std::size_t points = grid.alpha.size() * grid.beta.size();
  // Work and memory before the first point: every point once, the best again with profiles.
  DemandGameOptions certify = lower;
  certify.profiles = true;
  const double work = static_cast<double>(points) * solver.operations(lower) +
                      (options.certify_best ? solver.operations(certify) : 0.0);
  if (work > kMaxSolveOperations)
    throw Error(
        "pricing.grid",
        fmt::format("{} × {} = {} grid points need about {:.2g} steps ({:.2g} per point), more than the limit "
                    "of {:.0e} (about half an hour); use fewer grid points",
                    grid.alpha.size(), grid.beta.size(), points, work, solver.operations(lower), kMaxSolveOperations));
  require_memory(static_cast<long double>(points) * sizeof(PricingGridPoint),
                 fmt::format("the results of {} grid points", points), "pricing.grid", "use fewer grid points");
  PricingSearchResult result;
  result.grid.reserve(points);
  for (double alpha : grid.alpha)
    for (double beta : grid.beta) {
      PricingRule rule = scenario.pricing;
      rule.alpha = alpha;
      rule.beta = beta;
      const DemandGameSolution solution = solver.solve(rule, lower);
      result.solver = solution.solver;
      result.grid.push_back(
          {alpha, beta, expected_leader_payoff(*scenario.leader, solution.outcomes), solution.ne_gap});
      if (result.grid.back().leader_payoff > result.grid[result.best_index].leader_payoff)
        result.best_index = result.grid.size() - 1;
      if (options.progress) options.progress(result.grid.size(), points);
    }
  if (options.certify_best) {
    PricingRule rule = scenario.pricing;
    rule.alpha = result.best().alpha;
    rule.beta = result.best().beta;
    lower.profiles = true;
    result.best_solution = solver.solve(rule, lower);
    result.best_solution->leader_payoff = leader_payoff(scenario.leader, *result.best_solution);
    result.grid[result.best_index].ne_gap = result.best_solution->ne_gap;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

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

PricingGridEdge best_on_grid_edge(const PricingSearchResult& result) {
  SMG_CHECK(!result.grid.empty(), "{}", "an empty pricing grid");
  PricingGridEdge edge;
  edge.alpha = result.best().alpha;
  edge.beta = result.best().beta;
  const auto [alo, ahi] = std::minmax_element(result.grid.begin(), result.grid.end(),
                                              [](const auto& x, const auto& y) { return x.alpha < y.alpha; });
  const auto [blo, bhi] = std::minmax_element(result.grid.begin(), result.grid.end(),
                                              [](const auto& x, const auto& y) { return x.beta < y.beta; });
  if (alo->alpha < ahi->alpha) {  // an axis with one value is fixed, not searched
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
