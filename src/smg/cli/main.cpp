// smg: Stackelberg Markov games for real-time electricity pricing.
// Exit codes (docs/exit-codes.md): 0 success, 1 bad input, 2 bad usage, 3 an internal error.
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <ios>
#include <iostream>
#include <new>
#include <string>
#include <thread>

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
#include "smg/util/process_group.hpp"
#include "smg/version.hpp"
#ifdef SMG_WITH_MPI
#include "smg/util/mpi_process_group.hpp"
#endif

namespace {

constexpr int kBadInput = 1, kBadUsage = 2, kInternalError = 3;

/// An error's one message. In a run of several processes (mpirun) the first process says it
/// at once and then ends them all; another process waits a second first, so that an error
/// every process meets (the same input) is said once, and one only it meets (its shard's
/// memory) is said with its rank before it ends them all.
void say_error(const std::string& message) {
  const smg::ProcessGroup& group = smg::processes();
  if (group.root()) {
    fmt::print(stderr, "{}\n", message);
  } else {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    fmt::print(stderr, "{} (process {} of {})\n", message, group.rank(), group.size());
  }
  std::fflush(stderr);
}

/// What a command wrote to stdout must have arrived. A write that fails (a full disk under
/// `> result.json`, an I/O error) is an error naming stdout, exit 1, not success; a closed pipe
/// (`| head`) ends the run as SIGPIPE's default action would, silently with 128 + SIGPIPE (its
/// --out is in place: the commands write their files first). Called when a write failed, with
/// its errno, or at the end with 0.
int stdout_failed(int error) {
  if (error == EPIPE) return 128 + SIGPIPE;
  say_error(fmt::format("smg: error: stdout: writing failed ({}); what it holds is incomplete",
                        std::strerror(error != 0 ? error : EIO)));
  return kBadInput;
}

int run(int argc, char** argv) {
  // A failed write to stdout throws at once (std::ios_base::failure), with the write's errno.
  std::cout.exceptions(std::ios::badbit);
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
  const std::vector<std::string> args(argv + 1, argv + argc);
  app.parse_complete_callback([&app, &args] {
    smg::cli::refuse_empty_assignments(args);  // `--out= --quiet`: CLI11 took --quiet as the folder
    smg::cli::refuse_empty_values(app);
  });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {               // --help, --version
      std::cout.exceptions(std::ios::goodbit);  // CLI11 prints them; a failure is checked below
      const int code = smg::processes().root() ? app.exit(e) : 0;
      errno = 0;
      return std::fflush(stdout) != 0 || std::ferror(stdout) || !std::cout ? stdout_failed(errno) : code;
    }
    try {  // `--alpha= --beta 20`: CLI11 took --beta as the value and then met 20; say the cause
      smg::cli::refuse_empty_assignments(args);
    } catch (const CLI::ParseError& empty) {
      say_error(smg::cli::usage_error_message(app, empty, args));
      return kBadUsage;
    }
    say_error(smg::cli::usage_error_message(app, e, std::vector<std::string>(argv + 1, argv + argc)));
    return kBadUsage;
  } catch (const smg::InternalError& e) {
    say_error(fmt::format("smg: {} (a bug in smg {}; please report it)", e.what(), smg::version_string()));
    return kInternalError;
  } catch (const smg::SettingsError& e) {
    say_error(fmt::format("smg: error: {}", smg::app::describe(e, smg::app::FieldStyle::Flag)));
    return kBadUsage;
  } catch (const smg::Error& e) {
    say_error(fmt::format("smg: error: {}", smg::app::describe(e, smg::app::FieldStyle::Flag)));
    return kBadInput;
  } catch (const std::bad_alloc&) {
    const smg::MemoryBudget budget = smg::memory_budget();
    say_error(fmt::format("smg: error: out of memory in {} ({}; {:.3g} GB left: {}); nothing was written",
                          smg::cli::chosen_command(app), smg::cli::current_activity(),
                          static_cast<double>(budget.bytes) / 1e9, budget.source));
    return kBadInput;
  } catch (const std::ios_base::failure&) {
    return stdout_failed(errno);
  } catch (const std::exception& e) {
    say_error(fmt::format("smg: error: {}", e.what()));
    return kBadInput;
  }
  try {
    std::cout.flush();
  } catch (const std::ios_base::failure&) {
    return stdout_failed(errno);
  }
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) return stdout_failed(errno);
  return 0;
}

#ifndef SMG_WITH_MPI
/// The processes an MPI launcher says it started (1 when none did): a build without MPI under
/// `mpirun -np R` would run R whole jobs that write the same outputs at once.
long launched_processes() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* value = std::getenv(name)) return std::strtol(value, nullptr, 10);
  return 1;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  smg::cli::choose_wait_policy(argv);
  smg::cli::handle_interrupts();
#ifdef SMG_WITH_MPI
  smg::MpiSession mpi(argc, argv);  // mpirun -np R smg ...: R processes (docs/parallel.md)
#else
  if (const long r = launched_processes(); r > 1) {
    fmt::print(stderr,
               "smg: error: started as one of {} processes (mpirun), but this smg was built without MPI: each "
               "process would run the whole job and write the same outputs; run it alone, or build it with "
               "Open MPI installed (libopenmpi-dev, -DSMG_MPI=ON; docs/parallel.md)\n",
               r);
    return kBadUsage;
  }
#endif
  const int code = run(argc, argv);
  // A process that fails ends the others, which may wait for it in an exchange.
  if (code != 0 && smg::processes().size() > 1) smg::processes().abort(code);
  return code;
}
