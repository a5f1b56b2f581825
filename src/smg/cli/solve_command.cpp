// smg solve FILE: the demand game's equilibrium at the scenario's prices (app/solve.hpp).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "smg/app/solve.hpp"
#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/results/atomic_file.hpp"
#include "smg/results/metadata.hpp"
#include "smg/results/solution_files.hpp"
#include "smg/results/solution_json.hpp"
#include "smg/results/solution_table.hpp"

namespace smg::cli {
namespace {

/// Per-user arrays go to stdout only up to this many users unless --profiles asks.
constexpr std::size_t kStdoutProfileLimit = 1000;

struct SolveArgs {
  std::string file;
  std::string format = "table";
  std::string out;
  bool profiles = false;
  Logging logging;
  app::SolveSettings settings;
};

void run_solve(SolveArgs& args) {
  args.settings.record_delta_v = !args.out.empty();  // fip_trace.csv
  args.settings.share_users = true;                  // under mpirun (docs/parallel.md)
  args.settings.validate();
  const Scenario scenario = load_scenario(args.file);
  if (!args.out.empty()) check_output_directory(args.out);  // before the run, not after it
  const app::ProgressCallback progress = progress_printer(args.logging, "solve");
  app::SolveResult result = app::solve(scenario, args.settings, progress);
  // Under mpirun a profile shared across processes comes to rank 0 whole for the outputs that
  // read it user by user, else streamed into demands.npy and values.npy (docs/parallel.md).
  const bool per_user = args.format == "json" && (args.profiles || scenario.users_count() <= kStdoutProfileLimit);
  gather_profiles_for_outputs(result.solution, per_user, !args.out.empty());
  if (!writes_results()) {  // another process of an mpirun writes them
    if (!args.out.empty()) share_solution_files(result.solution);
    return;
  }
  note(args.logging, result.solution.brief_report());
  const Json metadata = solve_metadata(scenario, result);
  detail(args.logging, "options: " + metadata["options"].dump());
  if (!args.out.empty()) {
    write_solution_files(args.out, scenario, result.solution, metadata);
    detail(args.logging, fmt::format("wrote {}", args.out));
  }
  if (args.format == "json") {
    write_solution_json(std::cout, scenario, result.solution, per_user, metadata);  // streamed
    std::cout << '\n' << std::flush;
  } else {
    write_solution_table(std::cout, scenario, result.solution);  // row by row
  }
}

}  // namespace

void add_solve_command(CLI::App& app) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* cmd =
      app.add_subcommand("solve", "Solve the users' demand game at the scenario's prices (docs/model.md 3, 4.1-4.4)");
  cmd->add_option("FILE", args->file, "Scenario file (TOML)")->required();
  add_options(*cmd, app::lower_level_options(), args->settings.lower);
  cmd->add_option("--format", args->format, "Output on stdout: table (default) or json")
      ->check(one_of({"table", "json"}));
  cmd->add_option("--out", args->out, "Directory for summary.json, stages.csv, demands.csv/.npy, fip_trace.csv");
  cmd->add_flag(
      "--profiles", args->profiles,
      fmt::format("Put per-user demands and values in the JSON on stdout even above {} users", kStdoutProfileLimit));
  add_logging_flags(*cmd, args->logging);
  cmd->callback([args] { run_solve(*args); });
}

}  // namespace smg::cli
