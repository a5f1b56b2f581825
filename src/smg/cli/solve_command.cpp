// smg solve FILE: the demand game's equilibrium at the scenario's prices.
#include <cstdio>
#include <memory>

#include <fmt/format.h>

#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/demand_game/lifting.hpp"
#include "smg/io/solution_files.hpp"
#include "smg/io/solution_json.hpp"
#include "smg/io/solution_table.hpp"
#include "smg/model/error.hpp"
#include "smg/storage_game/nash_conv.hpp"

namespace smg::cli {
namespace {

/// Per-user arrays go to stdout only up to this many users unless --profiles asks.
constexpr std::size_t kStdoutProfileLimit = 1000;

struct SolveArgs {
  std::string file;
  std::string format = "table";
  std::string out;
  bool profiles = false;
  bool quiet = false;
  SolverFlags solver;
};

void run_solve(const SolveArgs& args) {
  const Scenario scenario = load_demand_game_scenario(args.file);
  DemandGameOptions options = args.solver.options(scenario);
  if (options.solver == DemandSolverKind::Fip) {
    note(args.quiet, fmt::format("running FIP on {} users ...", scenario.users_count()));
    options.fip.progress = fip_progress_reporter(args.quiet);
  }
  const DemandGameSolver solver(scenario);
  DemandGameSolution solution = solver.solve(scenario.pricing, options);
  if (options.fip.progress) fmt::print(stderr, "\n");
  note(args.quiet, solution.brief_report());
  // Storage: NashConv of the lifted equilibrium in the full game G1 (storage_game/nash_conv.hpp).
  if (has_storage(scenario.users)) {
    const NashConvResult lifted = lifted_policy_nashconv(StorageGame(scenario), scenario.users, solution);
    const ReportedNashConv v = reported_nashconv(lifted);
    solution.storage_nashconv =
        DemandGameSolution::StorageCertificate{v.sum_over_users, v.mean_per_user, lifted.method_name()};
  }
  if (!args.out.empty()) write_solution_files(args.out, scenario, solution);
  if (args.format == "json") {
    const bool per_user = args.profiles || scenario.users_count() <= kStdoutProfileLimit;
    fmt::print("{}\n", solution_json(scenario, solution, per_user).dump(2));
  } else {
    fmt::print("{}", solution_table(scenario, solution));
  }
}

}  // namespace

void add_solve_command(CLI::App& app) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* cmd =
      app.add_subcommand("solve", "Solve the users' demand game at the scenario's prices (SPEC 3, 4.1-4.4)");
  cmd->add_option("FILE", args->file, "Scenario file (TOML)")->required();
  args->solver.add_to(*cmd);
  cmd->add_option("--format", args->format, "Output on stdout: table (default) or json")
      ->check(CLI::IsMember({"table", "json"}));
  cmd->add_option("--out", args->out, "Directory for summary.json, stages.csv, demands.csv/.npy, fip_trace.csv");
  cmd->add_flag(
      "--profiles", args->profiles,
      fmt::format("Put per-user demands and values in the JSON on stdout even above {} users", kStdoutProfileLimit));
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr");
  cmd->callback([args] { run_solve(*args); });
}

}  // namespace smg::cli
