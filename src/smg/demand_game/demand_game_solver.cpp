#include "smg/demand_game/demand_game_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "smg/demand_game/stage_game.hpp"
#include "smg/leader/leader_payoff.hpp"
#include "smg/model/error.hpp"

namespace smg {
namespace {

// Users are processed in blocks of fixed size so that a block's values stay in cache
// across stage games, and partial sums are reduced in block order: the bytes of the
// result do not depend on the number of threads.
constexpr std::size_t kBlock = 4096;

struct StagePartials {
  double linear = 0, squares = 0, gap = 0;
};

// What the pass needs of one stage game. The NE gap (SPEC 4.4) of user i at d is
// f(BR) − f(d) where f(x) = c·x − a·x², c = θ_i − b − a·D_−i; d is a best response iff
// neither f(d + 1) − f(d) = c − a(2d + 1) nor f(d − 1) − f(d) = a(2d − 1) − c is > 0, i.e.
// iff b + a(D − 1) ≤ θ_i − a·d and θ_i − a(d + 1) ≤ b + a·D. Users clear of both bounds by
// `margin` (far more than the rounding of either side) have gain exactly 0 and skip the
// exact computation, which StageGame::best_response_gain does for the others.
struct StagePlan {
  double probability = 0, b = 0, price = 0, total = 0;
  double down_bound = 0, up_bound = 0;  // b + a(D − 1) + margin, b + a·D − margin
  double a = 0;
};

StagePlan plan_stage(const StageOutcome& o, double largest_theta, std::int32_t largest_dmax) {
  StagePlan p;
  p.probability = o.probability;
  p.a = o.a;
  p.b = o.b;
  p.price = o.price;
  p.total = o.total_demand;
  const double scale = largest_theta + std::abs(o.b) + o.a * (o.total_demand + 2.0 * largest_dmax + 2);
  const double margin = 1e-12 * scale;
  p.down_bound = o.b + o.a * (o.total_demand - 1) + margin;
  p.up_bound = o.b + o.a * o.total_demand - margin;
  return p;
}

// One pass per block of users over every stage game: each demand is found (`demand_of`)
// and stored, and the values, potential partials and NE gap accumulated with it.
template <class Stored, class DemandOf>
void fused_pass(const Population& users, const std::vector<StageGame>& games, const std::vector<StagePlan>& plans,
                Stored* profile, double* values, std::vector<StagePartials>& partials, DemandOf demand_of) {
  const std::size_t n = users.size();
  const std::size_t S = plans.size();
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  const double* theta = users.theta.data();
  const std::int32_t* dmin = users.dmin.data();
  const std::int32_t* dmax = users.dmax.data();
#pragma omp parallel for schedule(dynamic) if (blocks > 1)
  for (std::size_t blk = 0; blk < blocks; ++blk) {
    const std::size_t lo = blk * kBlock, hi = std::min(n, lo + kBlock);
    std::fill(values + lo, values + hi, 0.0);
    for (std::size_t s = 0; s < S; ++s) {
      const StagePlan& st = plans[s];
      Stored* out = profile + s * n;
      StagePartials p;
      for (std::size_t i = lo; i < hi; ++i) {
        const std::int32_t x = demand_of(s, i);
        out[i] = static_cast<Stored>(x);
        const double xd = x;
        values[i] += st.probability * (theta[i] - st.price) * xd;  // Pr·g_i, g_i = (θ_i − P)·d_i
        const double below = theta[i] - st.a * xd;                 // θ_i − a·d
        if ((x > dmin[i] && below < st.down_bound) || (x < dmax[i] && below - st.a > st.up_bound))
          p.gap = std::max(p.gap, games[s].best_response_gain(i, x, st.total));
        p.linear += (theta[i] - st.b) * xd;
        p.squares += xd * xd;
      }
      partials[blk * S + s] = p;
    }
  }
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

  // The lower level: per stage game the maximiser's threshold (profiles are written in
  // the evaluation pass below), or FIP's whole profile.
  std::vector<double> totals(S);
  std::vector<PotentialMaximiser::Threshold> thresholds;
  FipResult fip;
  if (options.solver == DemandSolverKind::Potential) {
    solution.solver = "potential";
    solution.selection = "global maximiser of the stage potential (greedy, ties to the lower user index)";
    if (options.profiles) thresholds.resize(S);
    for (int s = 0; s < S; ++s) {
      if (options.profiles) {
        thresholds[s] = maximiser_.threshold(coefficients[s]);
        totals[s] = static_cast<double>(thresholds[s].total);
      } else {
        totals[s] = static_cast<double>(maximiser_.total(coefficients[s]));
      }
    }
  } else {
    SMG_CHECK(options.profiles, "FIP always produces profiles");
    solution.solver = "fip";
    fip = run_fip(users, coefficients, reach_, options.fip);
    solution.selection = fmt::format("FIP best-response process from a random pure profile (seed {}){}",
                                     options.fip.seed, fip.trace.converged ? "" : ", NOT converged");
    solution.fip = std::move(fip.trace);
    totals = fip.totals;
  }
  for (int s = 0; s < S; ++s) {
    StageOutcome& o = solution.outcomes[s];
    o.total_demand = totals[s];
    o.price = o.a * o.total_demand + o.b;
    o.controllable = o.total_demand - o.e;
  }
  if (options.profiles) evaluate_profiles(solution, thresholds, fip.demands);
  if (scenario_.leader) solution.leader_payoff = expected_leader_payoff(*scenario_.leader, solution.outcomes);
  solution.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return solution;
}

void DemandGameSolver::evaluate_profiles(DemandGameSolution& solution,
                                         const std::vector<PotentialMaximiser::Threshold>& thresholds,
                                         const std::vector<std::int32_t>& fip_demands) const {
  const Population& users = scenario_.users;
  const std::size_t n = users.size();
  const std::size_t S = solution.outcomes.size();
  double largest_theta = 0;
  std::int32_t largest_dmax = 0;
  for (std::size_t i = 0; i < n; ++i) {
    largest_theta = std::max(largest_theta, users.theta[i]);
    largest_dmax = std::max(largest_dmax, users.dmax[i]);
  }
  std::vector<StageGame> games;
  std::vector<StagePlan> plans;
  games.reserve(S);
  for (const StageOutcome& o : solution.outcomes) {
    games.emplace_back(users, StageCoefficients{o.a, o.b});
    plans.push_back(plan_stage(o, largest_theta, largest_dmax));
  }
  const std::size_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<StagePartials> partials(blocks * S);
  solution.demands = DemandProfile(S, n, largest_dmax);
  solution.values = LargeBuffer<double>(n);
  const double* theta = users.theta.data();
  const std::int32_t* dmin = users.dmin.data();
  const std::int32_t* dmax = users.dmax.data();
  solution.demands.visit([&](auto* profile) {
    if (thresholds.empty()) {
      const std::int32_t* d = fip_demands.data();
      fused_pass(users, games, plans, profile, solution.values.data(), partials,
                 [d, n](std::size_t s, std::size_t i) { return d[s * n + i]; });
    } else {
      const PotentialMaximiser::Threshold* t = thresholds.data();
      fused_pass(users, games, plans, profile, solution.values.data(), partials,
                 [=](std::size_t s, std::size_t i) { return t[s].demand(i, theta[i], dmin[i], dmax[i]); });
    }
  });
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

}  // namespace smg
