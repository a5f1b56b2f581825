// The application layer's jobs as the CLI and Python call them (bench/README.md has the
// figures; bench/python_overhead.py compares smg.solve with BM_AppSolveSynthetic1M).
#include <benchmark/benchmark.h>

#include "smg/app/solve.hpp"
#include "smg/inputs/scenario_file.hpp"

namespace smg {
namespace {

// app::solve on scenarios/synthetic_1m.toml (read once, outside the timing): what `smg solve`
// runs between reading the file and writing the results, and what smg.solve runs in Python.
void BM_AppSolveSynthetic1M(benchmark::State& state) {
  static const Scenario scenario = load_scenario(SMG_SOURCE_DIR "/scenarios/synthetic_1m.toml");
  for (auto _ : state) {
    const app::SolveResult result = app::solve(scenario);
    benchmark::DoNotOptimize(result.solution.ne_gap);
  }
  state.SetLabel("10^6 users, 24 x 5 stage games: sort, profiles, values, NE gap, U");
}
BENCHMARK(BM_AppSolveSynthetic1M)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace smg
