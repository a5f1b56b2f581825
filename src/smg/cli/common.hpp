#pragma once
// What the sub-commands share: list arguments, the lower-level solver options, progress.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/model/scenario.hpp"

namespace smg::cli {

/// Loads a scenario for the demand game G2: checks linear utility and, if the users have
/// storage, that the G2 equilibrium lifts to the storage game (SPEC 3.5). Throws
/// smg::Error naming the file.
Scenario load_demand_game_scenario(const std::string& file);

/// "19,20,21" or a range "from:to:count" (e.g. "10:30:21"). Throws smg::Error naming `option`.
std::vector<double> parse_list(const std::string& text, const std::string& option);

/// --solver, --seed, --tolerance, --max-iterations: given ones override the scenario's [solver].
struct SolverFlags {
  std::optional<std::string> solver;
  std::optional<std::uint64_t> seed;
  std::optional<double> tolerance;
  std::optional<std::int64_t> max_iterations;

  void add_to(CLI::App& command);
  DemandGameOptions options(const Scenario& scenario) const;
};

/// --progress (on the main app): progress lines also when stderr is not a terminal.
extern bool force_progress;

/// What the command is doing now, for the out-of-memory message ("loading the scenario",
/// "learning the storage game by FP + MDP", …). Set by the commands at each step.
void set_activity(std::string what);
const std::string& current_activity();

/// A line on stderr (e.g. timing), only when it is a terminal and not --quiet; stdout
/// stays byte-for-byte reproducible.
void note(bool quiet, const std::string& line);

/// Progress on stderr, only when it is a terminal (or --progress) and not --quiet.
std::function<void(std::size_t, std::size_t)> progress_reporter(bool quiet, std::string what);

/// FIP progress on stderr ("FIP iteration k, max dV = x" on one line, at most 5 updates a
/// second), only when stderr is a terminal (or --progress) and not --quiet. The caller ends the line.
std::function<void(std::int64_t, double)> fip_progress_reporter(bool quiet);

}  // namespace smg::cli
