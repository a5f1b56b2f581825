// smg evaluate FILE --policy POLICY: values, leader payoff and NashConv of a stored policy
// (app/evaluate.hpp).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "smg/app/evaluate.hpp"
#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/results/metadata.hpp"
#include "smg/results/storage_files.hpp"

namespace smg::cli {
namespace {

struct EvaluateArgs {
  std::string file;
  std::string policy;
  std::string format = "table";
  Logging logging;
  app::EvaluateSettings settings;
};

void run_evaluate(const EvaluateArgs& args) {
  args.settings.validate();
  const Scenario scenario = load_scenario(args.file);
  const StorageGame game(scenario);
  std::string learned_for;
  // Under mpirun each process reads only its classes' policy when the evaluation shares them out.
  const app::EvaluationClasses classes = app::evaluation_classes(game, args.settings);
  const Policy policy = read_policy_file(args.policy, game, classes.first, classes.last, &learned_for);
  // The shapes match (read_policy checks them), but the game may differ in prices, θ or
  // physics: say so rather than evaluate another scenario's policy without a word.
  if (writes_results() && !args.logging.quiet && !learned_for.empty() && !scenario.source_sha256.empty() &&
      learned_for != scenario.source_sha256)
    fmt::print(stderr,
               "smg: warning: {}: was learned for another scenario (metadata.scenario_sha256 {}…), not {} "
               "(SHA-256 {}…); it is evaluated as a policy of this one\n",
               args.policy, learned_for.substr(0, 12), args.file, scenario.source_sha256.substr(0, 12));
  const app::EvaluateResult r = app::evaluate(game, policy, args.settings);
  if (!writes_results()) return;  // another process of an mpirun writes them (docs/parallel.md)
  note(args.logging, fmt::format("evaluation: {:.3f} s", r.evaluation.seconds));
  if (r.bound) note(args.logging, fmt::format("NashConv bound: {:.3f} s", r.bound->seconds));
  if (args.format == "json")
    write_evaluate_json(std::cout, scenario, game, r.evaluation, r.nashconv,
                        evaluate_metadata(scenario, r, args.policy), r.bound);
  else
    write_evaluate_table(std::cout, scenario, game, r.evaluation, r.nashconv, r.bound);  // row by row
}

}  // namespace

void add_evaluate_command(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  app::EvaluateSettings& s = args->settings;
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "Evaluate a storage-game policy: values, leader payoff, NashConv (docs/model.md 4.6)");
  cmd->add_option("FILE", args->file, "Scenario file (TOML)")->required();
  cmd->add_option("--policy", args->policy, "Policy file (JSON, as written by smg learn --out)")->required();
  add_options(*cmd, app::evaluate_options(), s);
  cmd->add_option("--format", args->format, "Output on stdout: table (default) or json")
      ->check(one_of({"table", "json"}));
  add_logging_flags(*cmd, args->logging);
  cmd->callback([args] { run_evaluate(*args); });
}

}  // namespace smg::cli
