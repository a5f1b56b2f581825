// smg learn FILE: FP + MDP on the storage game G1 (app/learn.hpp).
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "smg/app/learn.hpp"
#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/results/atomic_file.hpp"
#include "smg/results/metadata.hpp"
#include "smg/results/storage_files.hpp"

namespace smg::cli {
namespace {

struct LearnArgs {
  std::string file;
  std::string format = "table";
  std::string out;
  std::string track_users;
  Logging logging;
  app::LearnSettings settings;
};

void run_learn(LearnArgs& args) {
  if (!args.track_users.empty()) args.settings.track_users = parse_users(args.track_users, "track_users");
  args.settings.validate();
  const Scenario scenario = load_scenario(args.file);
  if (!args.out.empty()) check_output_directory(args.out);  // before the run, not after it
  const app::LearnResult r = app::learn(scenario, args.settings, progress_printer(args.logging, "learn"));
  if (!writes_results()) return;  // another process of an mpirun writes them (docs/parallel.md)
  note(args.logging, fmt::format("{}: {:.3f} s, of which {} {:.3f} s", r.learning.solver, r.learning.seconds,
                                 r.learning.certificate, r.learning.nashconv_seconds));
  if (r.cce_band)
    note(args.logging, fmt::format("CCE band: {:.3f} s ({} stage games, {} linear programs)", r.cce_band->seconds,
                                   r.cce_band->stages.size(), 2 * r.cce_band->stages.size()));
  const Json metadata = learn_metadata(scenario, r);
  detail(args.logging, "options: " + metadata["options"].dump());
  if (!args.out.empty()) {
    write_learning_files(args.out, scenario, r.game, r.learning, r.evaluation, metadata, r.bound, r.cce_band);
    detail(args.logging, fmt::format("wrote {}", args.out));
  }
  if (args.format == "json")
    write_learning_json(std::cout, scenario, r.game, r.learning, r.evaluation, metadata, r.bound, r.cce_band);
  else
    fmt::print("{}", learning_table(scenario, r.game, r.learning, r.evaluation, r.bound, r.cce_band));
}

}  // namespace

void add_learn_command(CLI::App& app) {
  auto args = std::make_shared<LearnArgs>();
  app::LearnSettings& s = args->settings;
  CLI::App* cmd = app.add_subcommand(
      "learn", "Learn the storage game's equilibrium by fictitious play with MDP best responses (docs/model.md 4.6)");
  cmd->add_option("FILE", args->file, "Scenario file (TOML)")->required();
  add_options(*cmd, app::learn_options(), s);
  add_setting(*cmd, "track_users", args->track_users,
              "Users whose classes' action probabilities are recorded, e.g. 1,241,300 (default: the classes whose "
              "policy changes the most, every storage class among them)");
  cmd->add_option("--format", args->format, "Output on stdout: table (default) or json")
      ->check(one_of({"table", "json"}));
  cmd->add_option("--out", args->out,
                  "Directory for learn.json, policy.json, nashconv.csv (cce: cce_gap.csv), action_probabilities.csv, "
                  "policy.csv");
  add_logging_flags(*cmd, args->logging);
  cmd->callback([args] { run_learn(*args); });
}

}  // namespace smg::cli
