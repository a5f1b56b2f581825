#include "smg/demand_game/demand_game_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "smg/demand_game/stage_game.hpp"
#include "smg/model/error.hpp"

namespace smg {
namespace {

// Users are evaluated in blocks of fixed size so that a block's values stay in cache
// across stage games, and partial sums are reduced in block order: the bytes of the
// result do not depend on the number of threads.
constexpr std::size_t kBlock = 4096;

struct StagePartials {
  double linear = 0, squares = 0, gap = 0;
};

void evaluate_profiles(const Population& users, DemandGameSolution& solution) {
  const std::size_t n = users.size();
  const std::size_t S = solution.outcomes.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<StageGame> games;
  games.reserve(S);
  for (const StageOutcome& o : solution.outcomes) games.emplace_back(users, StageCoefficients{o.a, o.b});
  std::vector<StagePartials> partials(blocks * S);
  solution.values.assign(n, 0.0);
  const std::int32_t* d = solution.demands.data();
  double* values = solution.values.data();
#pragma omp parallel for schedule(static) if (blocks > 1)
  for (std::size_t blk = 0; blk < blocks; ++blk) {
    const std::size_t lo = blk * kBlock, hi = std::min(n, lo + kBlock);
    for (std::size_t s = 0; s < S; ++s) {
      const StageOutcome& o = solution.outcomes[s];
      const StageGame& g = games[s];
      StagePartials p;
      for (std::size_t i = lo; i < hi; ++i) {
        const std::int32_t x = d[s * n + i];
        const double xd = x;
        values[i] += o.probability * (users.theta[i] - o.price) * xd;  // Pr·g_i, g_i = (θ_i − P)·d_i
        p.gap = std::max(p.gap, g.best_response_gain(i, x, o.total_demand));
        p.linear += (users.theta[i] - o.b) * xd;
        p.squares += xd * xd;
      }
      partials[blk * S + s] = p;
    }
  }
  double gap = 0, expected = 0;
  for (std::size_t s = 0; s < S; ++s) {
    StagePartials total;
    for (std::size_t blk = 0; blk < blocks; ++blk) {
      const StagePartials& p = partials[blk * S + s];
      total.linear += p.linear;
      total.squares += p.squares;
      total.gap = std::max(total.gap, p.gap);
    }
    StageOutcome& o = solution.outcomes[s];
    o.potential = total.linear - 0.5 * o.a * (total.squares + o.total_demand * o.total_demand);
    o.ne_gap = total.gap;
    gap = std::max(gap, total.gap);
    expected += o.probability * *o.potential;
  }
  solution.ne_gap = gap;
  solution.expected_potential = expected;
}

}  // namespace

DemandSolverKind parse_solver_kind(const std::string& name) {
  if (name == "potential") return DemandSolverKind::Potential;
  if (name == "fip") return DemandSolverKind::Fip;
  throw Error("solver", fmt::format("\"{}\" is not a solver, must be \"potential\" or \"fip\"", name));
}

DemandGameSolver::DemandGameSolver(const Scenario& scenario)
    : scenario_(scenario), maximiser_(scenario.users), reach_(scenario.chain.reach_probabilities()) {
  scenario.users.require_linear_utility("the demand game G2");
}

DemandGameSolution DemandGameSolver::solve(const PricingRule& pricing, const DemandGameOptions& options) const {
  const auto start = std::chrono::steady_clock::now();
  const RenewableChain& chain = scenario_.chain;
  const Population& users = scenario_.users;
  const std::size_t n = users.size();
  validate_pricing_on_chain(pricing, chain, n);

  DemandGameSolution solution;
  solution.pricing = pricing;
  solution.users = n;
  solution.stages = chain.stages();
  solution.levels = chain.levels();
  const int S = chain.stage_games();
  std::vector<StageCoefficients> coefficients(S);
  solution.outcomes.resize(S);
  for (int t = 0; t < chain.stages(); ++t)
    for (int l = 0; l < chain.levels(); ++l) {
      const int s = t * chain.levels() + l;
      StageOutcome& o = solution.outcomes[s];
      o.t = t;
      o.level = l;
      o.omega = chain.level(l);
      o.e = chain.energy(t, l);
      o.probability = reach_[s];
      coefficients[s] = pricing.coefficients(o.e, n);
      o.a = coefficients[s].a;
      o.b = coefficients[s].b;
    }

  std::vector<double> totals(S);
  if (options.solver == DemandSolverKind::Potential) {
    solution.solver = "potential";
    solution.selection = "global maximiser of the stage potential (greedy, ties to the lower user index)";
    if (options.profiles) solution.demands.resize(static_cast<std::size_t>(S) * n);
    for (int s = 0; s < S; ++s)
      totals[s] = static_cast<double>(
          options.profiles ? maximiser_.profile(coefficients[s], std::span(solution.demands).subspan(s * n, n))
                           : maximiser_.total(coefficients[s]));
  } else {
    SMG_CHECK(options.profiles, "FIP always produces profiles");
    solution.solver = "fip";
    FipResult fip = run_fip(users, coefficients, reach_, options.fip);
    solution.selection = fmt::format("FIP best-response process from a random pure profile (seed {}){}",
                                     options.fip.seed, fip.trace.converged ? "" : ", NOT converged");
    solution.demands = std::move(fip.demands);
    solution.fip = std::move(fip.trace);
    for (int s = 0; s < S; ++s)
      totals[s] =
          static_cast<double>(StageGame::total(std::span<const std::int32_t>(solution.demands).subspan(s * n, n)));
  }
  for (int s = 0; s < S; ++s) {
    StageOutcome& o = solution.outcomes[s];
    o.total_demand = totals[s];
    o.price = o.a * o.total_demand + o.b;
    o.controllable = o.total_demand - o.e;
  }
  if (solution.has_profiles()) evaluate_profiles(users, solution);
  solution.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return solution;
}

}  // namespace smg
