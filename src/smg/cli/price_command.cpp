// smg price FILE: the leader's best (α, β) on a grid.
#include <memory>

#include <fmt/format.h>

#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/io/solution_files.hpp"
#include "smg/io/solution_json.hpp"
#include "smg/io/solution_table.hpp"
#include "smg/leader/pricing_search.hpp"
#include "smg/model/error.hpp"

namespace smg::cli {
namespace {

struct PriceArgs {
  std::string file;
  std::string alpha, beta;
  std::string format = "table";
  std::string out;
  bool quiet = false;
  SolverFlags solver;
};

void run_price(const PriceArgs& args) {
  const Scenario scenario = load_demand_game_scenario(args.file);
  if (!scenario.leader)
    throw Error(fmt::format(
        "{}: leader: is missing; smg price needs the leader's costs ([leader] unit_cost, penalty, target)", args.file));
  // Each axis: the command line, else the scenario's grid, else its single pricing value.
  PricingGrid grid;
  grid.alpha = !args.alpha.empty() ? parse_list(args.alpha, "--alpha")
               : scenario.grid     ? scenario.grid->alpha
                                   : std::vector<double>{scenario.pricing.alpha};
  grid.beta = !args.beta.empty() ? parse_list(args.beta, "--beta")
              : scenario.grid    ? scenario.grid->beta
                                 : std::vector<double>{scenario.pricing.beta};
  for (const auto& [name, values] : {std::pair{"--alpha", &grid.alpha}, std::pair{"--beta", &grid.beta}})
    for (double v : *values)
      if (!(v > 0)) throw Error(name, fmt::format("value {} is not allowed, prices need alpha, beta > 0", v));

  PricingSearchOptions options;
  options.lower = args.solver.options(scenario);
  options.progress = progress_reporter(args.quiet, "pricing grid point");
  set_activity(fmt::format("searching the pricing grid ({} × {} points)", grid.alpha.size(), grid.beta.size()));
  const DemandGameSolver solver(scenario);
  const PricingSearchResult result = search_pricing(scenario, solver, grid, options);
  note(args.quiet, fmt::format("{} grid points solved in {:.3f} s", result.grid.size(), result.seconds));
  set_activity("writing the results");
  if (!args.out.empty()) write_pricing_files(args.out, scenario, result);
  if (args.format == "json")
    fmt::print("{}\n", pricing_json(scenario, result).dump(2));
  else
    fmt::print("{}", pricing_table(scenario, result));
}

}  // namespace

void add_price_command(CLI::App& app) {
  auto args = std::make_shared<PriceArgs>();
  CLI::App* cmd =
      app.add_subcommand("price", "Search the leader's best pricing parameters (alpha, beta) on a grid (SPEC 4.7)");
  cmd->add_option("FILE", args->file, "Scenario file (TOML)")->required();
  cmd->add_option("--alpha", args->alpha,
                  "alpha values: a list 19,20,21 or a range from:to:count (default: [pricing.grid])");
  cmd->add_option("--beta", args->beta, "beta values, as --alpha");
  args->solver.add_to(*cmd);
  cmd->add_option("--format", args->format, "Output on stdout: table (default) or json")
      ->check(CLI::IsMember({"table", "json"}));
  cmd->add_option("--out", args->out, "Directory for price.json and grid.csv");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr");
  cmd->callback([args] { run_price(*args); });
}

}  // namespace smg::cli
