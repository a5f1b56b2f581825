// smg: Stackelberg Markov games for real-time electricity pricing.
// Exit codes (docs/exit-codes.md): 0 success, 1 bad input, 2 bad usage, 3 an internal error.
#include <cstdio>
#include <exception>
#include <new>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "smg/app/field_names.hpp"
#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/cli/interrupt.hpp"
#include "smg/cli/usage_errors.hpp"
#include "smg/cli/wait_policy.hpp"
#include "smg/model/population.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/version.hpp"

namespace {

constexpr int kBadInput = 1, kBadUsage = 2, kInternalError = 3;

}  // namespace

int main(int argc, char** argv) {
  smg::cli::choose_wait_policy(argv);
  smg::cli::handle_interrupts();
  CLI::App app{
      "smg: Stackelberg Markov games for real-time electricity pricing.\n"
      "An aggregator sets the price rule, users with storage respond; smg computes the users'\n"
      "equilibria, the aggregator's best prices and what follows from them. The model: docs/model.md."};
  app.set_version_flag("--version", smg::version_string());
  app.require_subcommand(1);
  app.fallthrough();  // --progress after the sub-command too
  app.add_flag("--progress", smg::cli::force_progress,
               "Show progress on stderr even when it is not a terminal (e.g. in a log file)");
  smg::cli::add_solve_command(app);
  smg::cli::add_price_command(app);
  smg::cli::add_chain_command(app);
  smg::cli::add_report_command(app);
  smg::cli::add_learn_command(app);
  smg::cli::add_evaluate_command(app);
  // --progress is the main app's flag, also accepted after a command: say so in each one's help.
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    sub->footer(
        "Also: --progress (a flag of smg, accepted here too) shows progress on stderr even when it is not a "
        "terminal; --quiet silences it.");
  smg::cli::add_completion_command(app);
  app.parse_complete_callback([&app] { smg::cli::refuse_empty_values(app); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    fmt::print(stderr, "{}\n", smg::cli::usage_error_message(app, e, std::vector<std::string>(argv + 1, argv + argc)));
    return kBadUsage;
  } catch (const smg::InternalError& e) {
    fmt::print(stderr, "smg: {} (a bug in smg {}; please report it)\n", e.what(), smg::version_string());
    return kInternalError;
  } catch (const smg::SettingsError& e) {
    fmt::print(stderr, "smg: error: {}\n", smg::app::describe(e, smg::app::FieldStyle::Flag));
    return kBadUsage;
  } catch (const smg::Error& e) {
    fmt::print(stderr, "smg: error: {}\n", smg::app::describe(e, smg::app::FieldStyle::Flag));
    return kBadInput;
  } catch (const std::bad_alloc&) {
    const smg::MemoryBudget budget = smg::memory_budget();
    fmt::print(stderr, "smg: error: out of memory in {} ({}; {:.3g} GB left: {}); nothing was written\n",
               smg::cli::chosen_command(app), smg::cli::current_activity(), static_cast<double>(budget.bytes) / 1e9,
               budget.source);
    return kBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "smg: error: {}\n", e.what());
    return kBadInput;
  }
  return 0;
}
