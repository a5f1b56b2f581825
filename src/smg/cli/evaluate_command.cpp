// smg evaluate FILE --policy POLICY: values, leader payoff and NashConv of a stored policy.
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "smg/cli/commands.hpp"
#include "smg/io/scenario_file.hpp"
#include "smg/io/storage_files.hpp"
#include "smg/model/error.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/nash_conv.hpp"

namespace smg::cli {
namespace {

struct EvaluateArgs {
  std::string file;
  std::string policy;
  std::string method = "auto";
  std::string nashconv = "auto";
  std::uint64_t node_limit = 1'000'000;
  std::int64_t samples = 10'000;
  std::uint64_t seed = 1;
  std::string format = "table";
};

void run_evaluate(const EvaluateArgs& args) {
  const Scenario scenario = load_scenario(args.file);
  const StorageGame game(scenario);
  const Policy policy = read_policy_file(args.policy, game);
  EvaluationOptions options;
  options.method = parse_evaluation_method(args.method);
  options.node_limit = args.node_limit;
  options.samples = args.samples;
  options.seed = args.seed;
  const ProfileEvaluation evaluation = evaluate_profile(game, policy, options);
  std::optional<NashConvResult> nc;
  if (args.nashconv != "none") {
    NashConvOptions nc_options;
    nc_options.best_response = parse_best_response_class(args.nashconv);
    nc_options.node_limit = args.node_limit;
    nc = nash_conv(game, policy, nc_options);
  }
  if (args.format == "json")
    fmt::print("{}\n", evaluate_json(scenario, game, evaluation, nc).dump(2));
  else
    fmt::print("{}", evaluate_table(scenario, game, evaluation, nc));
}

}  // namespace

void add_evaluate_command(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* cmd =
      app.add_subcommand("evaluate", "Evaluate a storage-game policy: values, leader payoff, NashConv (SPEC 4.6)");
  cmd->add_option("FILE", args->file, "Scenario file (TOML)")->required();
  cmd->add_option("--policy", args->policy, "Policy file (JSON, as written by smg learn --out)")->required();
  cmd->add_option("--method", args->method, "auto (default), lattice, tree or montecarlo")
      ->check(CLI::IsMember({"auto", "lattice", "tree", "montecarlo"}));
  cmd->add_option("--nashconv", args->nashconv, "auto (default), tree, markov or none")
      ->check(CLI::IsMember({"auto", "tree", "markov", "none"}));
  cmd->add_option("--node-limit", args->node_limit, "Largest path tree evaluated exactly (default 1000000)");
  cmd->add_option("--samples", args->samples, "Monte Carlo paths (default 10000)");
  cmd->add_option("--seed", args->seed, "Monte Carlo seed (default 1)");
  cmd->add_option("--format", args->format, "Output on stdout: table (default) or json")
      ->check(CLI::IsMember({"table", "json"}));
  cmd->callback([args] { run_evaluate(*args); });
}

}  // namespace smg::cli
