#pragma once
// smg solve: the users' equilibrium of the demand game G2 at the scenario's prices (docs/model.md 3,
// 4.1–4.4), its NE-gap certificate, the leader's U and, with storage, the NashConv of the
// lifted equilibrium in the storage game G1 (docs/model.md 3.5).

#include <cstdint>
#include <optional>
#include <string>

#include "smg/app/option_table.hpp"
#include "smg/app/progress.hpp"
#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/model/scenario.hpp"
#include "smg/storage_game/storage_game.hpp"

namespace smg::app {

/// The lower-level solver of G2; an unset field takes the scenario's [solver] value.
struct LowerLevelSettings {
  std::optional<std::string> solver;           ///< "potential" (exact potential maximiser) or "fip"
  std::optional<std::uint64_t> seed;           ///< FIP's random initial profile
  std::optional<double> tolerance;             ///< FIP stops when max ΔV ≤ tolerance (≥ 0)
  std::optional<std::int64_t> max_iterations;  ///< FIP's K_max (≥ 1)

  /// Throws SettingsError naming the field ("solver", "tolerance", "max_iterations").
  void validate() const;
  /// The solver options these settings give on `scenario`. If the solver does not fit the price
  /// rule (require_solver_fits_rule: the potential maximiser for a two-tier rule), throws
  /// SettingsError naming "solver" when these settings chose it, else smg::Error (prefixed with
  /// the scenario's source) naming the scenario's key solver.method.
  DemandGameOptions options(const Scenario& scenario) const;
};

/// The options of the lower-level solver (app/option_table.hpp), for smg solve and smg price.
const OptionTable<LowerLevelSettings>& lower_level_options();

struct SolveSettings {
  LowerLevelSettings lower;
  /// FIP: keep ΔV_i^k of every user and iteration (n·K numbers, the fip_trace.csv columns).
  /// Default false: only max ΔV and the potentials per iteration.
  bool record_delta_v = false;
  /// Under mpirun (docs/parallel.md): the potential maximiser's users shared out across the
  /// processes, each keeping its part of the profile (DemandGameSolution::parts, which
  /// demand_game/shared_profile.hpp reads; smg solve's writers do). Ignored with storage (the
  /// lift reads the whole profile) and in a run of one process. Default false: every process
  /// solves whole.
  bool share_users = false;
  void validate() const { lower.validate(); }
};

struct SolveResult {
  DemandGameSolution solution;  ///< with profiles, U (if the scenario has leader costs), storage NashConv
  DemandGameOptions options;    ///< the solver's options, resolved (no progress callback)
};

/// Throws smg::Error naming the scenario's file if G2 does not apply (a utility table, or
/// storage that the G2 equilibrium cannot be lifted to), SettingsError on bad settings.
SolveResult solve(const Scenario& scenario, const SolveSettings& settings = {}, const ProgressCallback& progress = {});

/// Budgets FIP's trace (fip_trace_bytes): sets fip.trace_budget, which refuses a chunk of the
/// growing trace (FipTraceBudget) that does not fit the memory budget, and checks the first
/// chunk now, before the run. A refusal, before or during the run, is SettingsError naming
/// max_iterations when the settings gave it, else smg::Error (prefixed with the scenario's
/// source) naming solver.max_iterations; a run that converges early never asks for K_max's worth.
void require_fip_trace_memory(const Scenario& scenario, const SolveSettings& settings, FipOptions& fip);

/// The storage game G1 of `scenario`; its limits (states, actions per user) throw smg::Error
/// prefixed with the place of the user's [[users]] group (StorageGame's constructor does it,
/// for every command: scenario_place in model/scenario.hpp).
StorageGame storage_game(const Scenario& scenario);

/// Throws smg::Error (prefixed with the scenario's source) naming pricing.rule if the storage game
/// G1 does not apply to the scenario's price rule (one not affine in demand: two-tier).
void require_storage_game_rule(const Scenario& scenario);

}  // namespace smg::app
