// Demand game G2 and leader search benchmarks (bench/README.md has the figures).
#include <benchmark/benchmark.h>

#include <vector>

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/demand_game/potential_maximiser.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/leader/pricing_search.hpp"
#include "smg/leader/time_of_use_pricing.hpp"
#include "smg/util/random.hpp"

namespace smg {
namespace {

Population uniform_population(std::size_t n, std::uint64_t seed) {
  Population p;
  Rng rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    p.theta.push_back(0.9 + 0.6 * rng.uniform01());
    p.dmin.push_back(0);
    p.dmax.push_back(4);
    p.bmax.push_back(0);
    p.cmax.push_back(4);
    p.initial_storage.push_back(0);
  }
  return p;
}

// Example 2's chain and prices with n users drawn θ ~ U[0.9, 1.5], D = {0..4}; the
// renewable energy and α are scaled with n/50 so the stage games stay alike.
Scenario example1_like(std::size_t n) {
  Scenario s = load_scenario(SMG_SOURCE_DIR "/scenarios/example2_50_users.toml");
  s.users = uniform_population(n, 42);
  return s;
}

// One stage game at the synthetic scenario's noon prices: e = 3·10^6 per million users.
StageCoefficients noon(std::size_t n) {
  const double scale = static_cast<double>(n) / 1e6;
  PricingRule rule{1e6 * scale, 3e5 * scale, 1, 1};
  return rule.coefficients(0, 0, 3e6 * scale, n);
}

void BM_PotentialMaximiserTotals(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const Population p = uniform_population(n, 1);
  const PotentialMaximiser maximiser(p);
  const StageCoefficients c = noon(n);
  for (auto _ : state) benchmark::DoNotOptimize(maximiser.total(c));
  state.SetLabel("one stage game, totals only");
}
BENCHMARK(BM_PotentialMaximiserTotals)->Arg(1000)->Arg(10000)->Arg(1000000)->Unit(benchmark::kMicrosecond);

void BM_PotentialMaximiserProfile(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const Population p = uniform_population(n, 1);
  const PotentialMaximiser maximiser(p);
  const StageCoefficients c = noon(n);
  std::vector<std::int32_t> d(n);
  for (auto _ : state) benchmark::DoNotOptimize(maximiser.profile(c, d));
  state.SetLabel("one stage game, full profile");
}
BENCHMARK(BM_PotentialMaximiserProfile)->Arg(1000)->Arg(10000)->Arg(1000000)->Unit(benchmark::kMicrosecond);

// Whole G2 solve (21 stage games, profiles, certificate, values) by either solver.
void solve_g2(benchmark::State& state, DemandSolverKind kind) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const Scenario s = example1_like(n);
  const DemandGameSolver solver(s);
  DemandGameOptions options;
  options.solver = kind;
  options.fip.record_delta_v = false;
  std::int64_t iterations = 0;
  for (auto _ : state) {
    const DemandGameSolution sol = solver.solve(s.pricing, options);
    if (sol.fip) iterations = sol.fip->iterations;
    benchmark::DoNotOptimize(sol.ne_gap);
  }
  if (kind == DemandSolverKind::Fip) state.counters["fip_iterations"] = static_cast<double>(iterations);
}
void BM_G2SolvePotential(benchmark::State& state) { solve_g2(state, DemandSolverKind::Potential); }
void BM_G2SolveFip(benchmark::State& state) { solve_g2(state, DemandSolverKind::Fip); }
BENCHMARK(BM_G2SolvePotential)->Arg(50)->Arg(500)->Arg(2000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_G2SolveFip)->Arg(50)->Arg(500)->Arg(2000)->Unit(benchmark::kMillisecond);

const Scenario& synthetic_1m() {
  static const Scenario s = load_scenario(SMG_SOURCE_DIR "/scenarios/synthetic_1m.toml");
  return s;
}

void BM_Synthetic1MFullSolve(benchmark::State& state) {
  const Scenario& s = synthetic_1m();
  for (auto _ : state) {
    const DemandGameSolver solver(s);  // includes the one-time sort
    const DemandGameSolution sol = solver.solve(s.pricing, {});
    benchmark::DoNotOptimize(sol.ne_gap);
  }
  state.SetLabel("10^6 users, 24 x 5 stage games, profiles + values + NE gap");
}
BENCHMARK(BM_Synthetic1MFullSolve)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Synthetic1MGrid21x21(benchmark::State& state) {
  const Scenario& s = synthetic_1m();
  const DemandGameSolver solver(s);
  PricingSearchOptions options;
  options.certify_best = false;
  for (auto _ : state) benchmark::DoNotOptimize(search_pricing(s, solver, *s.grid, options).best_index);
  state.SetLabel("441 (alpha, beta) points, totals and each point's NE gap");
}
BENCHMARK(BM_Synthetic1MGrid21x21)->Unit(benchmark::kMillisecond)->Iterations(3);

// One grid point's lower level on the 10^6-user scenario, the 441 points of its grid in turn:
// totals only (certificate:0, the search before every point carried its NE gap) or with the
// NE-gap certificate the pricing search asks for now (certificate:1).
void BM_Synthetic1MGridPoint(benchmark::State& state) {
  const Scenario& s = synthetic_1m();
  const DemandGameSolver solver(s);
  DemandGameOptions options;
  options.profiles = false;
  options.certificate = state.range(0) == 1;
  std::size_t k = 0;
  for (auto _ : state) {
    PricingRule rule = s.pricing;
    rule.alpha = s.grid->alpha[k % s.grid->alpha.size()];
    rule.beta = s.grid->beta[(k / s.grid->alpha.size()) % s.grid->beta.size()];
    ++k;
    benchmark::DoNotOptimize(solver.solve(rule, options).outcomes.data());
  }
}
BENCHMARK(BM_Synthetic1MGridPoint)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("certificate")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(441);

// The best time-of-use tariff (docs/model.md 4.7b) on 10^6 users, 24 stages × 3 levels, three
// blocks: one sort of the users, O(K) per block, then the answer solved with profiles.
void BM_TimeOfUseBest1MUsers(benchmark::State& state) {
  static const Scenario s = load_scenario(SMG_SOURCE_DIR "/scenarios/pvdaq_hourly_1m_users.toml");
  const std::vector<TariffBlock> blocks = default_tariff_blocks(s.chain.stages());
  for (auto _ : state) benchmark::DoNotOptimize(search_time_of_use_pricing(s, blocks, {}, "compare_blocks"));
}
BENCHMARK(BM_TimeOfUseBest1MUsers)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace smg
