// smg: Stackelberg Markov games for real-time electricity pricing.
#include <cstdio>
#include <exception>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/cli/interrupt.hpp"
#include "smg/model/error.hpp"
#include "smg/model/population.hpp"

int main(int argc, char** argv) {
  smg::cli::handle_interrupts();
  CLI::App app{
      "smg: Stackelberg Markov games for real-time electricity pricing.\n"
      "An aggregator sets the price rule, users with storage respond; smg computes the users'\n"
      "equilibria, the aggregator's best prices and what follows from them."};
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const smg::Error& e) {
    fmt::print(stderr, "smg: error: {}\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    const smg::MemoryBudget budget = smg::memory_budget();
    fmt::print(stderr, "smg: error: out of memory while {} (memory left: {:.3g} GB, {}); nothing was written\n",
               smg::cli::current_activity(), static_cast<double>(budget.bytes) / 1e9, budget.source);
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "smg: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
