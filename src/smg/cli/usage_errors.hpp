#pragma once
// Usage errors as smg says them (docs/exit-codes.md, exit 2): "smg: error: " and the problem,
// with "did you mean …?" for a misspelt command or flag (within two edits), then where the
// usage is ("Run 'smg solve --help' for the flags.").

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace smg::cli {

/// The message of a usage error CLI11 raised while parsing `args` (argv without the program).
std::string usage_error_message(const CLI::App& app, const CLI::ParseError& error,
                                const std::vector<std::string>& args);

/// The command the parse chose, as a user types it: "smg chain estimate" ("smg" if none).
std::string chosen_command(const CLI::App& app);

/// Refuses an empty value given to a flag or argument of the chosen command (`--out ""`,
/// `--alpha "$UNSET"`, `smg solve ""`), and a value that is one of its flags (`--out $UNSET --quiet`:
/// the shell drops the empty word and the next flag would become the folder): throws
/// CLI::ValidationError naming the flag. Install as the main app's parse-complete callback,
/// which runs before any command does.
void refuse_empty_values(const CLI::App& app);

/// Refuses `--out=` (an empty value after '=', which CLI11 fills with the next word) in `args`
/// (argv without the program, up to a "--"): throws CLI::ValidationError naming the flag.
/// Call from the parse-complete callback, before refuse_empty_values.
void refuse_empty_assignments(const std::vector<std::string>& args);

}  // namespace smg::cli
