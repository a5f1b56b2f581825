#include "smg/leader/pricing_search.hpp"

#include <algorithm>
#include <chrono>

#include "smg/leader/leader_payoff.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"

namespace smg {

void require_pricing_inputs(const Scenario& scenario, const PricingGrid& grid) {
  if (!scenario.leader)
    throw Error("leader",
                "is missing; the pricing search needs the leader's costs ([leader] unit_cost, penalty, target)");
  if (grid.alpha.empty()) throw Error("pricing.grid.alpha", "is empty, must list at least one α");
  if (grid.beta.empty()) throw Error("pricing.grid.beta", "is empty, must list at least one β");
}

PricingSearchResult search_pricing(const Scenario& scenario, const DemandGameSolver& solver, const PricingGrid& grid,
                                   const PricingSearchOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  require_pricing_inputs(scenario, grid);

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
      if (options.progress) options.progress(result.grid.size(), points, result.best());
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

PricingGridEdge best_on_grid_edge(const PricingSearchResult& result) {
  return grid_edge(result.grid, result.best_index);
}

}  // namespace smg
