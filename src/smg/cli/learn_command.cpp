// smg learn FILE: FP + MDP on the storage game G1 (app/learn.hpp).
#include <filesystem>
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "smg/app/learn.hpp"
#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/cli/journal.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/results/atomic_file.hpp"
#include "smg/results/metadata.hpp"
#include "smg/results/run_journal.hpp"
#include "smg/results/storage_files.hpp"

namespace smg::cli {
namespace {

struct LearnArgs {
  std::string file;
  std::string format = "table";
  std::string out;
  std::string track_users;
  bool resume = false;
  Logging logging;
  app::LearnSettings settings;
};

/// The journal of a run with --out (cli/journal.hpp): resumed from with --resume, refused in
/// the way of a new run, saved after the learning's checkpoints. One process only (a run of
/// several keeps none; with --resume the solver refuses it).
void keep_learn_journal(const Scenario& scenario, const std::filesystem::path& journal, bool resume,
                        app::LearnSettings& s) {
  KeptJournal kept =
      keep_journal(journal, "learn", learn_journal_run(scenario, s), resume, "the iterations learned before are");
  s.journal.resume = std::move(kept.resume);
  if (!kept.save) return;
  s.journal.save = [save = std::move(kept.save)](std::span<const std::byte> state, std::int64_t iteration,
                                                 std::int64_t iterations) {
    save(state, fmt::format("{} of {} iterations are", iteration, iterations));
  };
}

void run_learn(LearnArgs& args) {
  if (!args.track_users.empty()) args.settings.track_users = parse_users(args.track_users, "track_users");
  args.settings.validate();
  if (args.resume) note_kept_journal(journal_path(args.out));  // an interrupt from here on says it is kept
  const Scenario scenario = load_scenario(args.file);
  if (!args.out.empty()) check_output_directory(args.out);  // before the run, not after it
  const std::filesystem::path journal = args.out.empty() ? "" : journal_path(args.out);
  if (!journal.empty()) keep_learn_journal(scenario, journal, args.resume, args.settings);
  const app::LearnResult r = app::learn(scenario, args.settings, progress_printer(args.logging, "learn"));
  if (!writes_results()) {  // another process of an mpirun: rank 0 writes the results (docs/parallel.md)
    // Each process of a sharded run holds only its classes' policy: it sends them to rank 0 as
    // rank 0 writes --out's per-class files.
    if (!args.out.empty() && r.learning.sharded)
      write_learning_files(args.out, scenario, r.game, r.learning, r.evaluation, Json(), r.bound, r.cce_band);
    return;
  }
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
    if (args.settings.journal.save) remove_journal(journal);
  }
  if (args.format == "json")
    write_learning_json(std::cout, scenario, r.game, r.learning, r.evaluation, metadata, r.bound, r.cce_band);
  else
    write_learning_table(std::cout, scenario, r.game, r.learning, r.evaluation, r.bound, r.cce_band);  // row by row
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
  cmd->add_flag("--resume", args->resume,
                "Continue a run that was interrupted, from the journal its --out DIR keeps (DIR.smg-journal), to the "
                "same results as a run never stopped");
  add_logging_flags(*cmd, args->logging);
  cmd->callback([args] {
    if (args->resume && args->out.empty())
      throw SettingsError("resume",
                          "needs --out DIR, the output folder of the interrupted run (its journal is "
                          "DIR.smg-journal)");
    run_learn(*args);
  });
}

}  // namespace smg::cli
