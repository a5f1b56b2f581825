// smg learn FILE: FP + MDP on the storage game G1 (SPEC 4.6).
#include <memory>

#include <fmt/format.h>

#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/io/scenario_file.hpp"
#include "smg/io/storage_files.hpp"
#include "smg/model/error.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/fictitious_play.hpp"

namespace smg::cli {
namespace {

struct LearnArgs {
  std::string file;
  std::int64_t iterations = 1000;
  std::uint64_t seed = 1;
  std::string variant = "sampled";
  std::string format = "table";
  std::string out;
  std::int64_t checkpoint_every = -1;
  std::string nashconv = "auto";
  std::uint64_t node_limit = 1'000'000;
  std::int64_t samples = 10'000;
  double policy_step_exponent = 1, belief_step_exponent = 1;
  bool quiet = false;
};

void run_learn(const LearnArgs& args) {
  // Validate everything before any work or output.
  const Scenario scenario = load_scenario(args.file);
  FictitiousPlayOptions options;
  options.iterations = args.iterations;
  options.seed = args.seed;
  options.variant = parse_fictitious_play_variant(args.variant);
  options.checkpoint_every = args.checkpoint_every;
  options.nashconv = args.nashconv != "none";
  if (options.nashconv) options.nashconv_options.best_response = parse_best_response_class(args.nashconv);
  options.nashconv_options.node_limit = args.node_limit;
  options.policy_step_exponent = args.policy_step_exponent;
  options.belief_step_exponent = args.belief_step_exponent;
  options.progress = progress_reporter(args.quiet, "FP+MDP iteration");
  EvaluationOptions evaluation;
  evaluation.node_limit = args.node_limit;
  evaluation.samples = args.samples;
  evaluation.seed = args.seed;
  if (args.samples < 2) throw Error("--samples", fmt::format("value {} is not allowed, must be ≥ 2", args.samples));
  const StorageGame game(scenario);
  if (options.nashconv_options.best_response == BestResponseClass::HistoryTree &&
      game.tree_nodes(args.node_limit + 1) > args.node_limit)
    throw Error("--nashconv", fmt::format("tree: the path tree has more than --node-limit = {} nodes; raise the limit "
                                          "or use --nashconv markov",
                                          args.node_limit));
  const FictitiousPlayResult result = fictitious_play(game, options);
  note(args.quiet,
       fmt::format("FP+MDP: {:.3f} s, of which NashConv {:.3f} s", result.seconds, result.nashconv_seconds));
  const ProfileEvaluation values = evaluate_profile(game, result.policy, evaluation);
  if (!args.out.empty()) write_learning_files(args.out, scenario, game, result, values);
  if (args.format == "json")
    fmt::print("{}\n", learning_json(scenario, game, result, values).dump(2));
  else
    fmt::print("{}", learning_table(scenario, game, result, values));
}

}  // namespace

void add_learn_command(CLI::App& app) {
  auto args = std::make_shared<LearnArgs>();
  CLI::App* cmd = app.add_subcommand(
      "learn", "Learn the storage game's equilibrium by fictitious play with MDP best responses (SPEC 4.6)");
  cmd->add_option("FILE", args->file, "Scenario file (TOML)")->required();
  cmd->add_option("--iterations", args->iterations, "FP iterations K (default 1000)")->check(CLI::PositiveNumber);
  cmd->add_option("--seed", args->seed, "Seed of the sampled episodes and of Monte Carlo evaluation (default 1)");
  cmd->add_option("--variant", args->variant,
                  "sampled (one sampled episode per iteration, default) or expected (exact E[D_-i])")
      ->check(CLI::IsMember({"sampled", "expected"}));
  cmd->add_option("--checkpoint-every", args->checkpoint_every,
                  "NashConv every k iterations; 0 log-spaced; default: every iteration if the path tree has <= 10^4 "
                  "nodes, else log-spaced");
  cmd->add_option("--nashconv", args->nashconv,
                  "Best responses for NashConv: auto (default), tree (exact, history-dependent), markov (MDP), none")
      ->check(CLI::IsMember({"auto", "tree", "markov", "none"}));
  cmd->add_option("--node-limit", args->node_limit, "Largest path tree evaluated exactly (default 1000000)");
  cmd->add_option("--samples", args->samples, "Monte Carlo paths when the tree is too large (default 10000)");
  cmd->add_option("--policy-step-exponent", args->policy_step_exponent,
                  "rho in alpha_k = k^-rho, in (0.5, 1] (default 1)");
  cmd->add_option("--belief-step-exponent", args->belief_step_exponent,
                  "rho in beta_k = k^-rho, in (0.5, 1] (default 1)");
  cmd->add_option("--format", args->format, "Output on stdout: table (default) or json")
      ->check(CLI::IsMember({"table", "json"}));
  cmd->add_option(
      "--out", args->out,
      "Directory for learn.json, policy.json, nashconv.csv, classes.csv, action_probabilities.csv, policy.csv");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr");
  cmd->callback([args] { run_learn(*args); });
}

}  // namespace smg::cli
