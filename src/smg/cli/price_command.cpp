// smg price FILE: the leader's best (α, β) on a grid (app/price.hpp).
#include <memory>

#include <fmt/format.h>

#include "smg/app/price.hpp"
#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/io/metadata.hpp"
#include "smg/io/scenario_file.hpp"
#include "smg/io/solution_files.hpp"
#include "smg/io/solution_json.hpp"
#include "smg/io/solution_table.hpp"

namespace smg::cli {
namespace {

struct PriceArgs {
  std::string file;
  std::string alpha, beta;
  std::string format = "table";
  std::string out;
  Logging logging;
  app::PriceSettings settings;
};

void run_price(PriceArgs& args) {
  if (!args.alpha.empty()) args.settings.alpha = parse_list(args.alpha, "alpha");
  if (!args.beta.empty()) args.settings.beta = parse_list(args.beta, "beta");
  args.settings.validate();
  const Scenario scenario = load_scenario(args.file);
  const app::PriceResult result = app::price(scenario, args.settings, progress_printer(args.logging, "price"));
  note(args.logging,
       fmt::format("{} grid points solved in {:.3f} s", result.search.grid.size(), result.search.seconds));
  const Json metadata = price_metadata(scenario, result);
  detail(args.logging, "options: " + metadata["options"].dump());
  if (!args.out.empty()) {
    write_pricing_files(args.out, scenario, result.search, metadata);
    detail(args.logging, fmt::format("wrote {}", args.out));
  }
  if (args.format == "json")
    fmt::print("{}\n", pricing_json(scenario, result.search, metadata).dump(2));
  else
    fmt::print("{}", pricing_table(scenario, result.search));
}

}  // namespace

void add_price_command(CLI::App& app) {
  auto args = std::make_shared<PriceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "price", "Search the leader's best pricing parameters (alpha, beta) on a grid (docs/model.md 4.7)");
  cmd->add_option("FILE", args->file, "Scenario file (TOML)")->required();
  add_setting(*cmd, "alpha", args->alpha,
              "alpha values: a list 19,20,21 or a range from:to:count (default: [pricing.grid])");
  add_setting(*cmd, "beta", args->beta, "beta values, as --alpha");
  add_lower_level_flags(*cmd, args->settings.lower);
  cmd->add_option("--format", args->format, "Output on stdout: table (default) or json")
      ->check(CLI::IsMember({"table", "json"}));
  cmd->add_option("--out", args->out, "Directory for price.json and grid.csv");
  add_logging_flags(*cmd, args->logging);
  cmd->callback([args] { run_price(*args); });
}

}  // namespace smg::cli
