#include "smg/app/solve.hpp"

#include <cmath>

#include "smg/demand_game/lifting.hpp"
#include "smg/leader/leader_payoff.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/process_group.hpp"

namespace smg::app {

const OptionTable<LowerLevelSettings>& lower_level_options() {
  static const OptionTable<LowerLevelSettings> table = [] {
    OptionTable<LowerLevelSettings> t;
    t.add("solver", SMG_OPTION(solver), "Lower-level solver of the demand game", {},
          choices_of(kDemandSolverKinds, {"exact potential maximiser", "FIP best-response process"}),
          fmt::format("the scenario's [solver] method, else {}", SolverSettings{}.method))
        .add("seed", SMG_OPTION(seed), "Seed of FIP's random initial profile", {}, {},
             fmt::format("the scenario's [solver] seed, else {}", SolverSettings{}.seed))
        .add("tolerance", SMG_OPTION(tolerance), "FIP stops when max dV ≤ tolerance", NumberRule::at_least(0), {},
             fmt::format("the scenario's [solver] tolerance, else {}", SolverSettings{}.tolerance))
        .add("max_iterations", SMG_OPTION(max_iterations), "FIP iteration limit K_max", NumberRule::at_least(1), {},
             fmt::format("the scenario's [solver] max_iterations, else {}", SolverSettings{}.max_iterations));
    return t;
  }();
  return table;
}

void LowerLevelSettings::validate() const {
  if (tolerance && !std::isfinite(*tolerance))
    throw SettingsError("tolerance", fmt::format("value {} is not allowed, must be a finite number ≥ 0", *tolerance));
  lower_level_options().validate(*this);
}

DemandGameOptions LowerLevelSettings::options(const Scenario& scenario) const {
  DemandGameOptions o;
  o.solver = parse_solver_kind(solver.value_or(scenario.solver.method));
  o.fip.seed = seed.value_or(scenario.solver.seed);
  o.fip.tolerance = tolerance.value_or(scenario.solver.tolerance);
  o.fip.max_iterations = max_iterations.value_or(scenario.solver.max_iterations);
  try {  // the potential maximiser needs an affine rule (two-tier takes fip only)
    require_solver_fits_rule(scenario.pricing, o.solver);
  } catch (const Error& e) {
    if (solver) throw SettingsError("solver", e.detail());  // --solver (solver=) chose it: a usage error
    const std::string where = scenario.source.empty() ? "" : scenario.source + ": ";
    throw Error(fmt::format("{}solver.method: {}", where, e.detail()));  // the scenario's [solver] chose it
  }
  return o;
}

StorageGame storage_game(const Scenario& scenario) { return StorageGame(scenario); }

void require_storage_game_rule(const Scenario& scenario) {
  try {
    StorageGame::require_price_rule(scenario.pricing);
  } catch (const Error& e) {
    if (scenario.source.empty()) throw;
    throw Error(fmt::format("{}: {}", scenario.source, e.what()));
  }
}

void require_fip_trace_memory(const Scenario& scenario, const SolveSettings& settings, FipOptions& fip) {
  const std::size_t n = scenario.users.size();
  const std::int64_t k_max = fip.max_iterations;
  const std::string delta_v = fip.record_delta_v ? fmt::format(" (ΔV of every user and iteration: {} values each)", n) : "";
  const std::string trace = fip.record_delta_v ? ", or run without the per-user trace (smg solve without --out)" : "";
  const bool by_setting = settings.lower.max_iterations.has_value();  // --max-iterations, max_iterations=
  const std::string source = scenario.source;
  // A rule not affine in D runs best-response dynamics, whose record of the profiles seen (its
  // cycle check) grows with the trace: it is in the same budget.
  const bool seen = !scenario.pricing.affine();
  const std::string name = seen ? "best-response dynamics' trace and record of the profiles seen" : "FIP's trace";
  // The same refusal before the run (its first chunk) and mid-run (each next chunk): it names
  // the setting that chose K_max, and the run stops before the memory is used.
  fip.trace_budget = [=](std::int64_t iterations, long double bytes) {
    const std::string what =
        iterations >= k_max
            ? fmt::format("{} of up to {} iterations on {} users{}", name, k_max, n, delta_v)
            : fmt::format("{}, grown to {} of up to {} iterations on {} users{},", name, iterations, k_max, n, delta_v);
    if (by_setting) {
      try {
        require_memory(bytes, what, "max_iterations", "lower `max_iterations`" + trace);
      } catch (const Error& e) {
        throw SettingsError("max_iterations", e.detail());
      }
      return;
    }
    try {
      require_memory(bytes, what, "solver.max_iterations",
                     "lower [solver] max_iterations (or give `max_iterations`)" + trace);
    } catch (const Error& e) {
      if (source.empty()) throw;
      throw Error(fmt::format("{}: {}", source, e.what()));
    }
  };
  const std::int64_t first = fip_trace_first_chunk(n, fip, seen);  // only the first chunk before the run
  fip.trace_budget(first, fip_trace_bytes(n, fip.record_delta_v, first, seen));
}

SolveResult solve(const Scenario& scenario, const SolveSettings& settings, const ProgressCallback& progress) {
  settings.validate();
  require_demand_game(scenario);
  if (has_storage(scenario.users)) require_storage_game_rule(scenario);  // the lift's certificate is G1's
  DemandGameOptions options = settings.lower.options(scenario);
  options.fip.record_delta_v = settings.record_delta_v;
  if (options.solver == DemandSolverKind::Fip) require_fip_trace_memory(scenario, settings, options.fip);
  if (progress && options.solver == DemandSolverKind::Fip)
    options.fip.progress = [&progress](std::int64_t k, double max_delta_v) {
      progress({"FIP iteration", k, 0, max_delta_v});
    };
  // With storage the lift reads the whole profile on every process: then each solves G2 whole.
  const bool share = settings.share_users && !has_storage(scenario.users);
  const DemandGameSolver solver(scenario, share ? processes() : one_process());
  SolveResult result{solver.solve(scenario.pricing, options), options};
  result.options.fip.progress = nullptr;
  DemandGameSolution& solution = result.solution;
  solution.leader_payoff = leader_payoff(scenario.leader, solution);
  // With storage: NashConv of the lifted equilibrium in the full game G1 (docs/model.md 3.5).
  if (has_storage(scenario.users)) {
    const NashConvResult lifted = lifted_policy_nashconv(storage_game(scenario), scenario.users, solution);
    const ReportedNashConv v = reported_nashconv(lifted);
    solution.storage_nashconv =
        DemandGameSolution::StorageCertificate{v.sum_over_users, v.mean_per_user, lifted.method_name()};
  }
  return result;
}

}  // namespace smg::app
