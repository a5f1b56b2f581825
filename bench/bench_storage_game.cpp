// Storage game G1: FP+MDP iteration cost at T = 24, 3 levels, bmax = 4, D = {0..4}, cmax = 8
// for n = 1000 and n = 100 distinct users (θ drawn: one class per user; issue 3's target
// ≥ 20 iterations/s excluding NashConv) and for 10^6 users in 100 classes (the bundled
// scenarios/storage_1m_users_100_classes.toml; issue 8's target: ≥ 20 iterations/s, ≤ 1 GB),
// the Markov NashConv every 10 iterations, Monte Carlo evaluation over classes, and exact
// path-tree evaluation on Example 3.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "smg/inputs/scenario_file.hpp"
#include "smg/storage_game/demand_exchange.hpp"
#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/storage_game/path_tree_evaluation.hpp"

namespace smg {
namespace {

// physics 0: ideal storage; 1: a battery with 90 % round trip, standing loss, rate limits and
// a throughput cost (issue 10), so b' is a lottery; 2: the same plus rooftop PV g = κ·e (the
// feasible actions then depend on (t, e): one action table per generation value).
Scenario storage_bench_scenario(std::int64_t users, int physics = 0) {
  std::vector<double> forecast;
  for (int t = 0; t < 24; ++t) forecast.push_back(3000 + 1000 * std::sin(2 * M_PI * t / 24.0));
  Scenario s;
  s.name = "storage bench";
  s.chain =
      RenewableChain(forecast, {300, 0, -300},
                     {{{5.0 / 11, 5.0 / 11, 1.0 / 11}, {1.0 / 4, 7.0 / 16, 5.0 / 16}, {2.0 / 9, 4.0 / 9, 1.0 / 3}}});
  s.pricing = {500, 600, 1, 1};
  UserGroup g;
  g.count = users;
  g.theta_distribution = ThetaDistribution{ThetaDistribution::Kind::Uniform, 0.8, 1.2, 7};
  g.dmin = 0, g.dmax = 4, g.bmax = 4, g.cmax = 8;
  if (physics > 0) {
    g.physics.charge_efficiency = g.physics.discharge_efficiency = std::sqrt(0.9);
    g.physics.standing_loss = 0.001;
    g.physics.charge_limit = g.physics.discharge_limit = 2.5;
    g.physics.throughput_cost = 0.01;
  }
  if (physics > 1) g.physics.generation_share = 1.5 / 3000;  // about 1.5 units at the mean e
  s.users = Population::from_groups({g});
  s.validate();
  return s;
}

Scenario million_users_in_100_classes() {
  return load_scenario(std::filesystem::path(SMG_SOURCE_DIR) / "scenarios/storage_1m_users_100_classes.toml");
}

// K FP iterations without NashConv; iterations/s is the figure (setup included).
// Arguments: iterations, variant (0 sampled, 1 expected), users (distinct; 0: the bundled
// 10^6 users in 100 classes), physics (see storage_bench_scenario).
void BM_StorageFpIterations(benchmark::State& state) {
  const Scenario s = state.range(2) == 0 ? million_users_in_100_classes()
                                         : storage_bench_scenario(state.range(2), static_cast<int>(state.range(3)));
  const StorageGame game(s);
  FictitiousPlayOptions o;
  o.iterations = state.range(0);
  o.nashconv = false;
  o.variant = state.range(1) == 0 ? FictitiousPlayVariant::Sampled : FictitiousPlayVariant::Expected;
  for (auto _ : state) benchmark::DoNotOptimize(fictitious_play(game, o).policy.probability.data());
  state.counters["fp_iterations_per_s"] =
      benchmark::Counter(static_cast<double>(o.iterations), benchmark::Counter::kIsIterationInvariantRate);
  // Policy (doubles over feasible actions), beliefs, best responses, StorageGame layout.
  state.counters["policy_MB"] = static_cast<double>(game.probabilities() * sizeof(double)) / 1e6;
  state.counters["states"] = static_cast<double>(game.states());
  state.counters["classes"] = static_cast<double>(game.classes());
}
BENCHMARK(BM_StorageFpIterations)
    ->ArgNames({"iterations", "variant", "users", "physics"})
    ->Args({50, 0, 1000, 0})
    ->Args({50, 1, 1000, 0})
    ->Args({50, 0, 1000, 1})
    ->Args({50, 1, 1000, 1})
    ->Args({50, 0, 1000, 2})
    ->Args({50, 1, 1000, 2})
    ->Args({200, 0, 100, 0})
    ->Args({200, 1, 100, 0})
    ->Args({200, 0, 0, 0})
    ->Args({200, 1, 0, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The default final evaluation of smg learn beyond the tree limit: Monte Carlo, 10^4 paths,
// on the 10^6 users in 100 classes (the uniform policy: every action feasible, the most work).
void BM_StorageMonteCarlo1MUsers100Classes(benchmark::State& state) {
  const Scenario s = million_users_in_100_classes();
  const StorageGame game(s);
  const Policy uniform = Policy::uniform(game);
  for (auto _ : state) benchmark::DoNotOptimize(evaluate_monte_carlo(game, uniform, 10'000, 1).values.data());
}
BENCHMARK(BM_StorageMonteCarlo1MUsers100Classes)->Unit(benchmark::kSecond)->UseRealTime();

// 50 iterations with the Markov-MDP NashConv every 10 iterations (6 evaluations).
void BM_StorageFpWithMarkovNashConv(benchmark::State& state) {
  const Scenario s = storage_bench_scenario(1000);
  const StorageGame game(s);
  FictitiousPlayOptions o;
  o.iterations = 50;
  o.checkpoint_every = 10;
  o.nashconv_options.best_response = BestResponseClass::MarkovMdp;
  double nashconv_seconds = 0, fp_seconds = 0;
  for (auto _ : state) {
    const StorageLearning r = fictitious_play(game, o);
    nashconv_seconds += r.nashconv_seconds / static_cast<double>(r.nashconv.size());
    fp_seconds += (r.seconds - r.nashconv_seconds) / 50;
  }
  state.counters["ms_per_nashconv"] = benchmark::Counter(1e3 * nashconv_seconds, benchmark::Counter::kAvgIterations);
  state.counters["ms_per_fp_iteration"] = benchmark::Counter(1e3 * fp_seconds, benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_StorageFpWithMarkovNashConv)->Unit(benchmark::kMillisecond)->UseRealTime();

// Exact evaluation (and history-dependent best responses) on Example 3's 39-node tree.
void BM_StoragePathTreeExample2(benchmark::State& state) {
  const Scenario s = load_scenario(std::filesystem::path(SMG_SOURCE_DIR) / "scenarios/example3_3_users.toml");
  const StorageGame game(s);
  const Policy uniform = Policy::uniform(game);
  const bool br = state.range(0) != 0;
  for (auto _ : state) benchmark::DoNotOptimize(evaluate_path_tree(game, uniform, br).evaluation.values.data());
}
BENCHMARK(BM_StoragePathTreeExample2)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// One demand exchange of the expected variant (docs/parallel.md): n classes × 72 stage games
// (T = 24, L = 3), the reproducible sum against plain additions in class order (what the
// exchange cost before it was reproducible), per term. Arg: n.
std::vector<double> exchange_contributions(std::size_t classes, std::size_t entries) {
  std::vector<double> x(classes * entries);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = 1e3 * std::sin(0.37 * static_cast<double>(k)) + 1e3;
  return x;
}

void BM_DemandExchangeReproducibleSum(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  constexpr std::size_t kEntries = 72;
  const std::vector<double> x = exchange_contributions(n, kEntries);
  std::vector<double> totals(kEntries);
  DemandExchange exchange(n);
  const ClassBlock all{0, n, x};
  for (auto _ : state) {
    exchange.total_demand(n, std::span(&all, 1), totals);
    benchmark::DoNotOptimize(totals.data());
  }
  state.counters["seconds_per_term"] = benchmark::Counter(static_cast<double>(n * kEntries),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}
BENCHMARK(BM_DemandExchangeReproducibleSum)->Arg(100)->Arg(10'000)->Unit(benchmark::kMicrosecond);

void BM_DemandExchangePlainSumInClassOrder(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  constexpr std::size_t kEntries = 72;
  const std::vector<double> x = exchange_contributions(n, kEntries);
  std::vector<double> totals(kEntries);
  for (auto _ : state) {
    std::fill(totals.begin(), totals.end(), 0.0);
    for (std::size_t c = 0; c < n; ++c)
      for (std::size_t e = 0; e < kEntries; ++e) totals[e] += x[c * kEntries + e];
    benchmark::DoNotOptimize(totals.data());
  }
  state.counters["seconds_per_term"] = benchmark::Counter(static_cast<double>(n * kEntries),
                                                     benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
}
BENCHMARK(BM_DemandExchangePlainSumInClassOrder)->Arg(100)->Arg(10'000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace smg
