#include "smg/leader/pricing_search.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

#include "smg/leader/leader_payoff.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/packet.hpp"
#include "smg/util/process_group.hpp"

namespace smg {
namespace {

/// A grid point as its process solved it: the point, the lower level's solver, and with
/// constraints the relative miss of the one it misses most (0 when none) and in words.
struct SolvedGridPoint {
  PricingGridPoint point;
  std::string solver;
  double miss = 0;
  std::string missed;
};

void pack(PacketWriter& out, const SolvedGridPoint& s) {
  out.put(s.point.alpha), out.put(s.point.beta), out.put(s.point.leader_payoff), out.put(s.point.ne_gap);
  out.put(s.point.feasible), out.put(s.solver), out.put(s.miss), out.put(s.missed);
}

void unpack(PacketReader& in, SolvedGridPoint& s) {
  in.get(s.point.alpha), in.get(s.point.beta), in.get(s.point.leader_payoff), in.get(s.point.ne_gap);
  in.get(s.point.feasible), in.get(s.solver), in.get(s.miss), in.get(s.missed);
}

}  // namespace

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
  const TariffConstraints& constraints = options.constraints;
  // The bills need every user's demands; U and the other constraints the totals only.
  lower.profiles = lower.solver == DemandSolverKind::Fip || constraints.needs_profiles();
  // Every point carries its NE gap (grid.csv's ne_gap), without storing its profile.
  lower.certificate = true;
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
  // The results. Once searched a point takes nothing more: price.json, the JSON and the table on
  // stdout are written point by point (results/price_files.hpp; results/solution_json_test
  // measures it on the heap).
  require_memory(static_cast<long double>(points) * sizeof(PricingGridPoint),
                 fmt::format("the results of {} × {} = {} grid points", grid.alpha.size(), grid.beta.size(), points),
                 "pricing.grid", "use fewer grid points ([pricing.grid] alpha and beta, or --alpha and --beta)");
  const int stages = scenario.chain.stages();
  const auto checks_at = [&](const DemandGameSolution& solution) {
    return check_constraints(constraints, solution.outcomes, stages,
                             constraints.needs_profiles() ? group_bills(scenario.users, solution)
                                                          : std::vector<GroupBill>{},
                             options.flat_bills);
  };
  // One point, solved by the process it is dealt to: what the grid keeps of it.
  const std::size_t columns = grid.beta.size();
  const auto solve_point = [&](std::size_t k) {
    PricingRule rule = scenario.pricing;
    rule.alpha = grid.alpha[k / columns];
    rule.beta = grid.beta[k % columns];
    const DemandGameSolution solution = solver.solve(rule, lower);
    SolvedGridPoint point{{rule.alpha, rule.beta, expected_leader_payoff(*scenario.leader, solution.outcomes),
                           solution.ne_gap, std::nullopt},
                          solution.solver, 0, {}};
    if (constraints.any()) {
      const std::vector<ConstraintCheck> checks = checks_at(solution);
      point.point.feasible = feasible(checks);
      const ConstraintMiss miss = largest_miss(checks);
      point.miss = miss.by, point.missed = miss.what;
    }
    return point;
  };
  PricingSearchResult result;
  result.grid.reserve(points);
  std::optional<std::size_t> best, best_any;  // the best feasible point, the best of all
  // The point that misses the constraints by the least (relative), for the error when none holds.
  std::size_t nearest = 0;
  double nearest_miss = std::numeric_limits<double>::infinity();
  std::string nearest_what;
  // Every process records every point in grid order, whichever process solved it.
  const auto record = [&](const SolvedGridPoint& solved) {
    const std::size_t k = result.grid.size();
    result.solver = solved.solver;
    const PricingGridPoint& point = result.grid.emplace_back(solved.point);
    if (point.feasible == false && solved.miss < nearest_miss)
      nearest = k, nearest_miss = solved.miss, nearest_what = solved.missed;
    if (!best_any || point.leader_payoff > result.grid[*best_any].leader_payoff) best_any = k;
    if (point.feasible.value_or(true) && (!best || point.leader_payoff > result.grid[*best].leader_payoff)) best = k;
    result.best_index = best.value_or(0);
  };
  // With R processes the points are dealt in rounds of R runs of `run` consecutive points, run
  // j of a round to process j (neighbours cost about the same), about kRounds rounds in all,
  // and each round's points are exchanged: every process then holds the grid a process alone
  // would have (docs/parallel.md). Alone, every point is a round (progress after each).
  constexpr std::size_t kRounds = 32;
  const ProcessGroup& group = processes();
  const auto R = static_cast<std::size_t>(group.size()), rank = static_cast<std::size_t>(group.rank());
  const std::size_t run = R == 1 ? 1 : std::max<std::size_t>(1, points / (R * kRounds));
  for (std::size_t first = 0; first < points; first += R * run) {
    const std::size_t count = std::min(R * run, points - first);
    if (R == 1) {
      record(solve_point(first));
    } else {
      PacketWriter out;
      for (std::size_t k = first + rank * run; k < std::min(first + (rank + 1) * run, first + count); ++k)
        pack(out, solve_point(k));
      const std::vector<std::vector<std::byte>> packets = exchange_packets(group, out.bytes());
      for (std::size_t p = 0; p < R && p * run < count; ++p) {
        PacketReader in(packets[p]);
        for (std::size_t k = p * run; k < std::min((p + 1) * run, count); ++k) {
          SolvedGridPoint solved;
          unpack(in, solved);
          record(solved);
        }
        SMG_CHECK(in.done(), "process {}'s grid points from {} were not read whole", p, first + p * run);
      }
    }
    if (options.progress) options.progress(result.grid.size(), points, result.grid[best.value_or(*best_any)]);
  }
  if (!best)
    throw Error("constraints",
                fmt::format("no point of the {} × {} grid satisfies them; the nearest, (α, β) = ({:g}, {:g}), misses "
                            "by {:.3g} % ({}); relax the constraints or search other prices",
                            grid.alpha.size(), grid.beta.size(), result.grid[nearest].alpha,
                            result.grid[nearest].beta, 100 * nearest_miss, nearest_what));
  result.best_index = *best;
  if (options.certify_best || constraints.any()) {
    PricingRule rule = scenario.pricing;
    rule.alpha = result.best().alpha;
    rule.beta = result.best().beta;
    result.best_solution = solver.solve(rule, certify);
    result.best_solution->leader_payoff = leader_payoff(scenario.leader, *result.best_solution);
    result.grid[result.best_index].ne_gap = result.best_solution->ne_gap;
  }
  if (constraints.any()) {
    result.best_checks = checks_at(*result.best_solution);
    result.unconstrained_best_index = *best_any;
    if (*best_any != *best) {  // the constraints that keep the answer from the best of all points
      PricingRule rule = scenario.pricing;
      rule.alpha = result.grid[*best_any].alpha;
      rule.beta = result.grid[*best_any].beta;
      for (const ConstraintCheck& c : checks_at(solver.solve(rule, lower)))
        if (!c.holds) result.binding.push_back(c.name);
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

PricingGridEdge best_on_grid_edge(const PricingSearchResult& result) {
  return grid_edge(result.grid, result.best_index);
}

}  // namespace smg
