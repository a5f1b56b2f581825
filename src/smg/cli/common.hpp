#pragma once
// What the sub-commands share: settings fields as flags (their names from app/field_names),
// list arguments, the lower-level solver flags, progress on stderr.

#include <array>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "smg/app/field_names.hpp"
#include "smg/app/learn.hpp"
#include "smg/app/progress.hpp"
#include "smg/app/solve.hpp"

namespace smg::cli {

/// Adds the flag of settings field `field` (app/field_names: `max_iterations` → --max-iterations).
template <class T>
CLI::Option* add_setting(CLI::App& command, std::string_view field, T& value, const std::string& help) {
  return command.add_option(app::field_name(field, app::FieldStyle::Flag), value, help);
}

/// "19,20,21" or a range "from:to:count" (e.g. "10:30:21"). Throws SettingsError naming `field`.
std::vector<double> parse_list(const std::string& text, const std::string& field);

/// "low:high" (e.g. "19:21"), as given: whether low ≤ high is the settings' check. Throws
/// SettingsError naming `field`.
std::array<double, 2> parse_bounds(const std::string& text, const std::string& field);

/// --solver, --seed, --tolerance, --max-iterations of the lower-level solver.
void add_lower_level_flags(CLI::App& command, app::LowerLevelSettings& settings);

/// --progress (of the main app): progress on stderr also when it is not a terminal.
extern bool force_progress;

/// The last step the job reported ("FP+MDP iteration 37/1000", a report phase, …), or
/// "before any progress was reported": for the out-of-memory message.
std::string current_activity();

/// The FP + MDP flags of `smg learn` except --seed: --iterations, --variant, --averaging, --checkpoint-every,
/// --nashconv, --node-limit, --samples, --policy-step-exponent, --belief-step-exponent.
void add_learn_flags(CLI::App& command, app::LearnSettings& settings);

/// A line on stderr (e.g. timing), only when it is a terminal and not --quiet; stdout
/// stays byte-for-byte reproducible.
void note(bool quiet, const std::string& line);

/// Progress on stderr, only when it is a terminal (or --progress) and not --quiet (at most 10 updates a
/// second): "what done/total" on one line, FIP as "FIP iteration k, max dV = x", each phase
/// of a job as "smg CMD: phase" on its own line.
app::ProgressCallback progress_printer(bool quiet, std::string command);

}  // namespace smg::cli
