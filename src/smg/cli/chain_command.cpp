// smg chain estimate: the renewable chain estimated from a measured time series (docs/model.md 5.2).
#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "smg/app/chain_estimate.hpp"
#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/renewables/time_series.hpp"
#include "smg/results/atomic_file.hpp"
#include "smg/results/chain_json.hpp"
#include "smg/results/metadata.hpp"

namespace smg::cli {
namespace {

struct EstimateArgs {
  std::string csv, time_column, value_column;
  std::string levels;
  std::string format = "table";
  std::string out;
  app::ChainEstimateSettings settings;
};

void run_estimate(EstimateArgs& args) {
  if (!args.levels.empty()) args.settings.levels = parse_list(args.levels, "levels");
  args.settings.validate();
  // Before the estimate: --out is neither a directory nor the --csv file it would replace.
  if (!args.out.empty()) {
    try {
      check_output_file(args.out, args.csv);
    } catch (const Error& e) {
      throw SettingsError("out", e.what());
    }
  }
  const app::ChainEstimateResult r =
      app::estimate_chain(read_time_series(args.csv, {args.time_column, args.value_column}), args.settings);
  if (!writes_results()) return;  // another process of an mpirun writes them (docs/parallel.md)
  const ChainEstimationReport report{r.series, r.replicates, r.estimate};
  // The JSON, the TOML and the table streamed, to stdout or to the file (results/chain_json.hpp).
  const auto write = [&](std::ostream& out) {
    if (args.format == "json") {
      write_chain_json(out, report, chain_metadata(args.csv, args.time_column, args.value_column, args.settings));
      out << '\n';
    } else if (args.format == "toml") {
      write_chain_toml(out, report);
    } else {
      write_chain_table(out, report);
    }
  };
  if (args.out.empty()) {
    write(std::cout);
    std::cout << std::flush;
  } else {
    write_file_atomically(args.out, write);
  }
}

}  // namespace

void add_chain_command(CLI::App& app) {
  CLI::App* chain =
      app.add_subcommand("chain", "The renewable chain: estimate it from measured data (docs/model.md 5.2)");
  chain->require_subcommand(1);

  auto args = std::make_shared<EstimateArgs>();
  CLI::App* cmd = chain->add_subcommand(
      "estimate", "Estimate forecast, error levels and transition matrix from a CSV time series of power");
  cmd->add_option("--csv", args->csv, "CSV file with a header row")->required();
  cmd->add_option("--time-column", args->time_column, "Name of the ISO-8601 timestamp column (with UTC offset)")
      ->required();
  cmd->add_option("--value-column", args->value_column, "Name of the power column (W, mean over each interval)")
      ->required();
  add_setting(*cmd, "layout", args->settings.layout,
              "month-days: replicates = months, stages = days 1..N, value = daily energy; "
              "day-hours: replicates = days, stages = 24 hours, value = hourly energy")
      ->required()
      ->check(one_of({"month-days", "day-hours"}));
  add_setting(*cmd, "from", args->settings.from, "First local date used, YYYY-MM-DD (default: the series' first)");
  add_setting(*cmd, "to", args->settings.to, "Last local date used, inclusive (default: the series' last)");
  add_setting(*cmd, "days", args->settings.days,
              "month-days: stages per month (days 1..N, default 7); day-hours: use only days 1..N of each month");
  add_setting(*cmd, "scale", args->settings.scale, "Multiply every energy (kWh) by this (default 1)");
  auto* levels = add_setting(*cmd, "levels", args->levels,
                             "Error levels in matrix order, e.g. --levels=20,0,-20 (deviations go to the nearest)");
  auto* auto_levels =
      add_setting(*cmd, "auto_levels", args->settings.auto_levels,
                  "K symmetric levels spaced by the mean absolute deviation, highest first (default 3)");
  levels->excludes(auto_levels);
  add_setting(*cmd, "round_levels", args->settings.round_levels,
              "Round the automatic spacing to a multiple of this (default: none)");
  cmd->add_flag("--per-stage", args->settings.per_stage,
                "One transition matrix per step t -> t+1 instead of one pooled matrix");
  cmd->add_flag("--nonnegative", args->settings.nonnegative,
                "Map each deviation to the nearest level that keeps forecast + level >= 0 (for diurnal data)");
  add_setting(*cmd, "smoothing", args->settings.smoothing,
              "Add-lambda smoothing of the counts (lambda > 0); without it a row with no observations is an error");
  add_setting(*cmd, "empty_rows", args->settings.empty_rows,
              "Without --smoothing, a transition row with no observations is an error (default) or, with stay, "
              "q(w|w) = 1 (reported; meant for --per-stage --initial empirical, where that level is unreachable)")
      ->check(one_of({"error", "stay"}));
  add_setting(*cmd, "initial", args->settings.initial,
              "Initial distribution: uniform (default) or empirical (stage-1 frequencies)")
      ->check(one_of({"uniform", "empirical"}));
  add_setting(*cmd, "incomplete", args->settings.incomplete,
              "A replicate with an incomplete day: skip (default, reported) or error")
      ->check(one_of({"skip", "error"}));
  cmd->add_option("--format", args->format, "table (default), json, or toml (a [renewables] table for a scenario file)")
      ->check(one_of({"table", "json", "toml"}));
  cmd->add_option("--out", args->out, "Write the output to this file (atomically) instead of stdout");
  cmd->callback([args] { run_estimate(*args); });
}

}  // namespace smg::cli
