#pragma once
// Aggregation of a time series into a matrix ζ[r][t] of replicates × stages (docs/model.md 5.2).
//   month-days: replicates = months, stages = days 1..N of the month, value = that day's energy
//               (the source study: six months, N = 7);
//   day-hours:  replicates = days, stages = the 24 hours of the day, value = that hour's energy.
// The value column is mean power in W over each interval starting at its stamp, so an interval
// holds value × step / 1000 kWh (step = the series' regular spacing, in hours); ζ is in kWh
// times `scale`. Days and hours are the stamps' local ones. A day is complete when it has a
// non-blank value at every step; a replicate with an incomplete day is skipped (and reported)
// or is an error, as asked.

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "smg/renewables/time_series.hpp"

namespace smg {

enum class ReplicateLayout { MonthDays, DayHours };

enum class IncompleteRule {
  Skip,   ///< leave out a replicate that has an incomplete day, and report it
  Error,  ///< throw smg::Error naming the first incomplete day
};

struct AggregationOptions {
  ReplicateLayout layout = ReplicateLayout::MonthDays;
  /// First and last local date used (inclusive). Default: the series' first and last dates.
  std::optional<std::chrono::year_month_day> from, to;
  /// month-days: the number of stages N (days 1..N of each month), default 7.
  /// day-hours: if set, only days 1..N of each month are replicates (default: every day).
  std::optional<int> days;
  /// Multiplies every ζ (the study scales daily energy to its users' demand), default 1.
  double scale = 1.0;
  IncompleteRule incomplete = IncompleteRule::Skip;
};

/// A replicate or day left out, and why.
struct SkippedItem {
  std::string label;   ///< "2012-04" (a month) or "2012-04-17" (a day)
  std::string reason;  ///< e.g. "2012-04-17 has 0 of 96 values"
};

struct ReplicateMatrix {
  ReplicateLayout layout = ReplicateLayout::MonthDays;
  std::vector<std::string> replicate_labels;  ///< "2012-01" or "2012-01-03", in time order
  std::vector<std::string> stage_labels;      ///< "day 1", … or "00:00", …
  std::vector<std::vector<double>> values;    ///< ζ[r][t], kWh × scale
  std::vector<SkippedItem> skipped;           ///< in time order
  std::string from, to;                       ///< the date range used, YYYY-MM-DD
  double step_minutes = 0;                    ///< the series' sampling step
  double scale = 1.0;

  int replicates() const { return static_cast<int>(values.size()); }
  int stages() const { return static_cast<int>(stage_labels.size()); }
};

/// Builds ζ. Throws smg::Error (naming the series' file) if the series is not regular (its
/// step must divide a day), the range holds no data, a day is incomplete under
/// IncompleteRule::Error, or no replicate is left.
ReplicateMatrix aggregate_replicates(const TimeSeries& series, const AggregationOptions& options);

/// "month-days" or "day-hours".
std::string layout_name(ReplicateLayout layout);

}  // namespace smg
