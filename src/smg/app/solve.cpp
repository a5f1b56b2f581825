#include "smg/app/solve.hpp"

#include <cmath>

#include "smg/demand_game/lifting.hpp"
#include "smg/leader/leader_payoff.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/util/error.hpp"

namespace smg::app {

void LowerLevelSettings::validate() const {
  if (solver && *solver != "potential" && *solver != "fip")
    throw SettingsError("solver", fmt::format("\"{}\" is not a solver, must be potential or fip", *solver));
  if (tolerance && !(std::isfinite(*tolerance) && *tolerance >= 0))
    throw SettingsError("tolerance", fmt::format("value {} is not allowed, must be a finite number ≥ 0", *tolerance));
  if (max_iterations && *max_iterations < 1)
    throw SettingsError("max_iterations", fmt::format("value {} is not allowed, must be ≥ 1", *max_iterations));
}

DemandGameOptions LowerLevelSettings::options(const Scenario& scenario) const {
  DemandGameOptions o;
  o.solver = parse_solver_kind(solver.value_or(scenario.solver.method));
  o.fip.seed = seed.value_or(scenario.solver.seed);
  o.fip.tolerance = tolerance.value_or(scenario.solver.tolerance);
  o.fip.max_iterations = max_iterations.value_or(scenario.solver.max_iterations);
  return o;
}

void require_demand_game(const Scenario& scenario) {
  try {
    smg::require_demand_game(scenario.users, scenario.chain);
  } catch (const Error& e) {
    if (scenario.source.empty()) throw;
    throw Error(fmt::format("{}: {}", scenario.source, e.what()));
  }
}

SolveResult solve(const Scenario& scenario, const SolveSettings& settings, const ProgressCallback& progress) {
  settings.validate();
  require_demand_game(scenario);
  DemandGameOptions options = settings.lower.options(scenario);
  options.fip.record_delta_v = settings.record_delta_v;
  if (progress && options.solver == DemandSolverKind::Fip)
    options.fip.progress = [&progress](std::int64_t k, double max_delta_v) {
      progress({"FIP iteration", k, 0, max_delta_v});
    };
  const DemandGameSolver solver(scenario);
  SolveResult result{solver.solve(scenario.pricing, options), options};
  result.options.fip.progress = nullptr;
  DemandGameSolution& solution = result.solution;
  solution.leader_payoff = leader_payoff(scenario.leader, solution);
  // With storage: NashConv of the lifted equilibrium in the full game G1 (docs/model.md 3.5).
  if (has_storage(scenario.users)) {
    const NashConvResult lifted = lifted_policy_nashconv(StorageGame(scenario), scenario.users, solution);
    const ReportedNashConv v = reported_nashconv(lifted);
    solution.storage_nashconv =
        DemandGameSolution::StorageCertificate{v.sum_over_users, v.mean_per_user, lifted.method_name()};
  }
  return result;
}

}  // namespace smg::app
