// smg chain estimate: the renewable chain estimated from a measured time series (SPEC 5.2).
#include <algorithm>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/io/atomic_file.hpp"
#include "smg/io/chain_json.hpp"
#include "smg/model/error.hpp"
#include "smg/renewables/chain_estimation.hpp"
#include "smg/renewables/replicate_matrix.hpp"
#include "smg/renewables/time_series.hpp"

namespace smg::cli {
namespace {

struct EstimateArgs {
  std::string csv, time_column, value_column, layout;
  std::string from, to;
  std::optional<int> days;
  double scale = 1.0;
  std::string levels;
  std::optional<int> auto_levels;
  double round_levels = 0;
  bool per_stage = false;
  bool nonnegative = false;
  std::optional<double> smoothing;
  std::string initial = "uniform";
  std::string incomplete = "skip";
  std::string empty_rows = "error";
  std::string format = "table";
  std::string out;
};

/// Library errors name option keys ("smoothing", "levels[1]"); say them as the flags the user typed.
[[noreturn]] void rethrow_as_option(const Error& e) {
  if (e.key().empty() || e.key() == "transition") throw Error(e.detail());
  std::string key = e.key().substr(0, e.key().find('['));
  std::replace(key.begin(), key.end(), '_', '-');
  throw Error(fmt::format("--{}: {}", key, e.detail()));
}

void run_estimate(const EstimateArgs& args) {
  AggregationOptions aggregation;
  ChainEstimationOptions estimation;
  try {
    aggregation.layout = args.layout == "day-hours" ? ReplicateLayout::DayHours : ReplicateLayout::MonthDays;
    if (!args.from.empty()) aggregation.from = parse_date(args.from, "from");
    if (!args.to.empty()) aggregation.to = parse_date(args.to, "to");
    aggregation.days = args.days;
    aggregation.scale = args.scale;
    aggregation.incomplete = args.incomplete == "error" ? IncompleteRule::Error : IncompleteRule::Skip;
    if (!args.levels.empty()) estimation.levels = parse_list(args.levels, "levels");
    if (args.auto_levels) estimation.auto_levels = *args.auto_levels;
    estimation.round_levels = args.round_levels;
    estimation.per_stage = args.per_stage;
    estimation.nonnegative_energy = args.nonnegative;
    estimation.smoothing = args.smoothing;
    estimation.empirical_initial = args.initial == "empirical";
    estimation.fill_empty_rows = args.empty_rows == "stay";
  } catch (const Error& e) {
    rethrow_as_option(e);
  }

  // Read, aggregate, estimate, build the chain (its checks: rows sum to 1, e ≥ 0), then write.
  set_activity("reading the time series " + args.csv);
  const TimeSeries series = read_time_series(args.csv, {args.time_column, args.value_column});
  std::optional<ReplicateMatrix> zeta;
  std::optional<ChainEstimate> estimate;
  try {
    zeta = aggregate_replicates(series, aggregation);
    estimate = estimate_chain(*zeta, estimation);
  } catch (const Error& e) {
    rethrow_as_option(e);
  }
  try {
    (void)to_renewable_chain(*estimate);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: the estimated chain is not valid: {}; choose other levels or a larger --scale",
                            args.csv, e.what()));
  }

  const ChainEstimationReport report{series, *zeta, *estimate};
  std::string text;
  if (args.format == "json")
    text = chain_json(report).dump(2) + "\n";
  else if (args.format == "toml")
    text = chain_toml(report);
  else
    text = chain_table(report);
  if (args.out.empty())
    fmt::print("{}", text);
  else
    write_file_atomically(args.out, text);
}

}  // namespace

void add_chain_command(CLI::App& app) {
  CLI::App* chain = app.add_subcommand("chain", "The renewable chain: estimate it from measured data (SPEC 5.2)");
  chain->require_subcommand(1);

  auto args = std::make_shared<EstimateArgs>();
  CLI::App* cmd = chain->add_subcommand(
      "estimate", "Estimate forecast, error levels and transition matrix from a CSV time series of power");
  cmd->add_option("--csv", args->csv, "CSV file with a header row")->required();
  cmd->add_option("--time-column", args->time_column, "Name of the ISO-8601 timestamp column (with UTC offset)")
      ->required();
  cmd->add_option("--value-column", args->value_column, "Name of the power column (W, mean over each interval)")
      ->required();
  cmd->add_option("--layout", args->layout,
                  "month-days: replicates = months, stages = days 1..N, value = daily energy; "
                  "day-hours: replicates = days, stages = 24 hours, value = hourly energy")
      ->required()
      ->check(CLI::IsMember({"month-days", "day-hours"}));
  cmd->add_option("--from", args->from, "First local date used, YYYY-MM-DD (default: the series' first)");
  cmd->add_option("--to", args->to, "Last local date used, inclusive (default: the series' last)");
  cmd->add_option("--days", args->days,
                  "month-days: stages per month (days 1..N, default 7); day-hours: use only days 1..N of each month");
  cmd->add_option("--scale", args->scale, "Multiply every energy (kWh) by this (default 1)");
  auto* levels = cmd->add_option("--levels", args->levels,
                                 "Error levels in matrix order, e.g. --levels=20,0,-20 (deviations go to the nearest)");
  auto* auto_levels =
      cmd->add_option("--auto-levels", args->auto_levels,
                      "K symmetric levels spaced by the mean absolute deviation, highest first (default 3)");
  levels->excludes(auto_levels);
  cmd->add_option("--round-levels", args->round_levels,
                  "Round the automatic spacing to a multiple of this (default: none)");
  cmd->add_flag("--per-stage", args->per_stage, "One transition matrix per step t -> t+1 instead of one pooled matrix");
  cmd->add_flag("--nonnegative", args->nonnegative,
                "Map each deviation to the nearest level that keeps forecast + level >= 0 (for diurnal data)");
  cmd->add_option("--smoothing", args->smoothing,
                  "Add-lambda smoothing of the counts (lambda > 0); without it a row with no observations is an error");
  cmd->add_option("--empty-rows", args->empty_rows,
                  "Without --smoothing, a transition row with no observations is an error (default) or, with stay, "
                  "q(w|w) = 1 (reported; meant for --per-stage --initial empirical, where that level is unreachable)")
      ->check(CLI::IsMember({"error", "stay"}));
  cmd->add_option("--initial", args->initial,
                  "Initial distribution: uniform (default) or empirical (stage-1 frequencies)")
      ->check(CLI::IsMember({"uniform", "empirical"}));
  cmd->add_option("--incomplete", args->incomplete,
                  "A replicate with an incomplete day: skip (default, reported) or error")
      ->check(CLI::IsMember({"skip", "error"}));
  cmd->add_option("--format", args->format, "table (default), json, or toml (a [renewables] table for a scenario file)")
      ->check(CLI::IsMember({"table", "json", "toml"}));
  cmd->add_option("--out", args->out, "Write the output to this file (atomically) instead of stdout");
  cmd->callback([args] { run_estimate(*args); });
}

}  // namespace smg::cli
