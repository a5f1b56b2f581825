// smg price FILE: the leader's best (α, β) on a grid, optionally refined (app/price.hpp).
#include <filesystem>
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "smg/app/price.hpp"
#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/cli/journal.hpp"
#include "smg/inputs/scenario_file.hpp"
#include "smg/results/atomic_file.hpp"
#include "smg/results/metadata.hpp"
#include "smg/results/price_files.hpp"
#include "smg/results/run_journal.hpp"
#include "smg/util/process_group.hpp"

namespace smg::cli {
namespace {

struct PriceArgs {
  std::string file;
  std::string alpha, beta;
  std::string alpha_bounds, beta_bounds, gamma1_bounds, gamma2_bounds;
  std::string exact_alpha_bounds, exact_beta_bounds;
  std::string format = "table";
  std::string out;
  bool resume = false;
  Logging logging;
  app::PriceSettings settings;
};

/// The journal of a storage-game search with --out (cli/journal.hpp): resumed from with
/// --resume, refused in the way of a new run, saved after the search's steps. One process only
/// (a run of several keeps none; with --resume the search refuses it).
void keep_price_journal(const Scenario& scenario, const std::filesystem::path& journal, bool resume,
                        app::PriceSettings& s) {
  KeptJournal kept =
      keep_journal(journal, "price", price_journal_run(scenario, s), resume, "the grid points finished before are");
  s.journal.resume = std::move(kept.resume);
  if (!kept.save) return;
  s.journal.save = [save = std::move(kept.save)](std::span<const std::byte> state, std::size_t done,
                                                 std::size_t points) {
    save(state, fmt::format("{} of {} grid points are", done, points));
  };
}

void run_price(PriceArgs& args) {
  app::PriceSettings& s = args.settings;
  if (!args.alpha.empty()) s.alpha = parse_list(args.alpha, "alpha");
  if (!args.beta.empty()) s.beta = parse_list(args.beta, "beta");
  for (auto [text, field, bounds] : {std::tuple{&args.alpha_bounds, "refine_alpha_bounds", &s.refine_alpha_bounds},
                                     std::tuple{&args.beta_bounds, "refine_beta_bounds", &s.refine_beta_bounds},
                                     std::tuple{&args.gamma1_bounds, "refine_gamma1_bounds", &s.refine_gamma1_bounds},
                                     std::tuple{&args.gamma2_bounds, "refine_gamma2_bounds", &s.refine_gamma2_bounds},
                                     std::tuple{&args.exact_alpha_bounds, "exact_alpha_bounds", &s.exact_alpha_bounds},
                                     std::tuple{&args.exact_beta_bounds, "exact_beta_bounds", &s.exact_beta_bounds}})
    if (!text->empty()) *bounds = parse_bounds(*text, field);
  s.validate();
  if (args.resume) note_kept_journal(journal_path(args.out));  // an interrupt from here on says it is kept
  const Scenario scenario = load_scenario(args.file);
  if (!args.out.empty()) check_output_directory(args.out);  // before the run, not after it
  const std::filesystem::path journal = args.out.empty() ? "" : journal_path(args.out);
  if (!journal.empty() && app::searches_storage_grid(scenario, s)) {
    keep_price_journal(scenario, journal, args.resume, s);
  } else if (args.resume) {
    throw SettingsError("resume", "continues a search on the storage game; this run searches the demand game G2 "
                                  "(or exactly), which keeps no journal: run it without --resume");
  }
  const app::PriceResult result = app::price(scenario, s, progress_printer(args.logging, "price"));
  if (!writes_results()) return;  // another process of an mpirun writes them (docs/parallel.md)
  if (result.exact)
    note(args.logging, fmt::format("exact optimum: {} boxes in {:.3f} s", result.exact->boxes, result.exact->seconds));
  else
    note(args.logging,
         fmt::format("{} grid points solved in {:.3f} s", result.grid.alpha.size() * result.grid.beta.size(),
                     result.storage ? result.storage->seconds : result.search.seconds));
  if (result.bound) note(args.logging, fmt::format("NashConv bound of the answer: {:.3f} s", result.bound->seconds));
  const Json metadata = price_metadata(scenario, result);
  detail(args.logging, "options: " + metadata["options"].dump());
  if (!args.out.empty()) {
    write_price_files(args.out, scenario, result, metadata);
    detail(args.logging, fmt::format("wrote {}", args.out));
    if (s.journal.save) remove_journal(journal);
  }
  if (args.format == "json") {
    write_price_json(std::cout, scenario, result, metadata);  // streamed
    std::cout << '\n' << std::flush;
  } else
    write_price_table(std::cout, scenario, result);  // row by row
}

}  // namespace

void add_price_command(CLI::App& app) {
  auto args = std::make_shared<PriceArgs>();
  app::PriceSettings& s = args->settings;
  CLI::App* cmd = app.add_subcommand(
      "price",
      "Search the leader's best pricing parameters (alpha, beta) on a grid, against the demand game where it applies, "
      "else the storage game by FP + MDP (docs/model.md 4.7, docs/pricing.md)");
  cmd->add_option("FILE", args->file, "Scenario file (TOML)")->required();
  add_setting(*cmd, "alpha", args->alpha,
              "alpha values: a list 19,20,21 or a range from:to:count (default: [pricing.grid])");
  add_setting(*cmd, "beta", args->beta, "beta values, as --alpha");
  add_options(*cmd, app::price_options(), s);
  add_setting(*cmd, "refine_alpha_bounds", args->alpha_bounds,
              "Refinement range of alpha, low:high (default: the grid's alpha range)");
  add_setting(*cmd, "refine_beta_bounds", args->beta_bounds,
              "Refinement range of beta, low:high (default: the grid's beta range)");
  add_setting(*cmd, "refine_gamma1_bounds", args->gamma1_bounds,
              "Refinement range of gamma1, low:high (default: gamma1 stays fixed)");
  add_setting(*cmd, "refine_gamma2_bounds", args->gamma2_bounds,
              "Refinement range of gamma2, low:high (default: gamma2 stays fixed)");
  add_setting(*cmd, "exact_alpha_bounds", args->exact_alpha_bounds,
              "search = exact: the box's alpha range, low:high (default: the grid's alpha range)");
  add_setting(*cmd, "exact_beta_bounds", args->exact_beta_bounds,
              "search = exact: the box's beta range, low:high (default: the grid's beta range)");
  cmd->add_flag("--without-storage", s.without_storage,
                "Price the same users without their batteries (every bmax = 0, battery keys at their defaults, own "
                "generation kept): against the scenario as given, what the batteries are worth to the leader");
  cmd->add_flag("--compare", s.compare,
                "G2: lay the answer beside the flat tariff, the scenario's prices and (study rule) the per-stage rule "
                "at its exact optimum: peak, PAR, revenue, U, each group's bill (price.json's comparison)");
  cmd->add_option("--format", args->format, "Output on stdout: table (default) or json")
      ->check(one_of({"table", "json"}));
  cmd->add_option("--out", args->out, "Directory for price.json, grid.csv (and policy.json on the storage game)");
  cmd->add_flag("--resume", args->resume,
                "Continue a storage-game search that was interrupted, from the journal its --out DIR keeps "
                "(DIR.smg-journal), to the same results as a run never stopped");
  add_logging_flags(*cmd, args->logging);
  cmd->callback([args] {
    if (args->resume && args->out.empty())
      throw SettingsError("resume", "needs --out DIR, the output folder of the interrupted run (its journal is "
                                    "DIR.smg-journal)");
    run_price(*args);
  });
}

}  // namespace smg::cli
