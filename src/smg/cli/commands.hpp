#pragma once
// One function per sub-command: each adds itself to the app with its options and the
// callback that runs it. The callbacks load inputs, call the library, hand the result to
// the writers; they compute nothing themselves.

#include <CLI/CLI.hpp>

namespace smg::cli {

void add_solve_command(CLI::App& app);
void add_price_command(CLI::App& app);
void add_chain_command(CLI::App& app);
void add_report_command(CLI::App& app);
void add_learn_command(CLI::App& app);
void add_evaluate_command(CLI::App& app);
void add_completion_command(CLI::App& app);

}  // namespace smg::cli
