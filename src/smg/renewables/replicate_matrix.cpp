#include "smg/renewables/replicate_matrix.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>

#include <fmt/format.h>

#include "smg/util/error.hpp"

namespace smg {
namespace {

constexpr std::int64_t kSecondsPerDay = 86400;
constexpr std::int64_t kSecondsPerHour = 3600;
constexpr int kMaxMonthDays = 28;  // every month has days 1..28

/// What one local day of the series holds.
struct DayData {
  int values = 0;              // non-blank values
  double energy = 0;           // kWh × scale
  std::vector<double> hours;   // kWh × scale per local hour
  std::size_t first_line = 0;  // for messages
};

std::int64_t floor_mod(std::int64_t a, std::int64_t b) { return ((a % b) + b) % b; }

/// The most common spacing of consecutive stamps: the series' regular step.
std::int64_t regular_step(const TimeSeries& s) {
  if (s.rows() < 2)
    throw Error(fmt::format("{}: has {} data row; a series needs at least two to know its step", s.source, s.rows()));
  std::map<std::int64_t, std::size_t> spacing;
  for (std::size_t i = 1; i < s.rows(); ++i) ++spacing[s.utc_seconds(i) - s.utc_seconds(i - 1)];
  std::int64_t step = 0;
  std::size_t most = 0;
  for (const auto& [gap, count] : spacing)
    if (count > most) most = count, step = gap;
  if (kSecondsPerDay % step != 0)
    throw Error(fmt::format(
        "{}: the rows are {} s apart, which does not divide a day; resample to a step such as 15 min", s.source, step));
  for (std::size_t i = 0; i < s.rows(); ++i)
    if (floor_mod(s.local_seconds[i], step) != 0)
      throw Error(fmt::format("{}:{}: timestamp is off the regular {}-minute grid of the series", s.source, s.lines[i],
                              step / 60));
  return step;
}

std::chrono::year_month_day ymd(std::chrono::local_days d) {
  return std::chrono::year_month_day(std::chrono::sys_days(d.time_since_epoch()));
}
std::chrono::local_days local(std::chrono::year_month_day d) {
  return std::chrono::local_days(std::chrono::sys_days(d).time_since_epoch());
}

std::string month_label(std::chrono::year_month_day d) {
  return fmt::format("{:04}-{:02}", static_cast<int>(d.year()), static_cast<unsigned>(d.month()));
}

/// The local days of a series' date range, read in one pass, and the replicates of each layout
/// made from them (each complete or skipped with its reason).
struct DaysOfRange {
  using local_days = std::chrono::local_days;
  DaysOfRange(const TimeSeries& s, const AggregationOptions& o) : series(s), options(o) {}
  const TimeSeries& series;
  const AggregationOptions& options;
  std::int64_t step = 0;
  int per_day = 0;
  local_days first, last, from, to;
  std::string range;
  local_days lo, hi;          ///< the days where the range and the series overlap
  std::vector<DayData> days;  ///< lo..hi

  const DayData* day_at(local_days d) const {
    return d < lo || d > hi ? nullptr : &days[static_cast<std::size_t>((d - lo).count())];
  }

  /// Per local day in the range, its values and energies.
  void read(double kwh_per_value) {
    // One pass over the rows of the range: per local day, its values and energies. Only the
    // days lo..hi where the range and the series overlap can have rows (a range far beyond the
    // series costs nothing); the days without rows are skipped as runs (below).
    lo = std::max(from, first), hi = std::min(to, last);
    if (lo <= hi) days.resize(static_cast<std::size_t>((hi - lo).count() + 1));
    bool any = false;
    for (std::size_t i = 0; i < series.rows(); ++i) {
      const local_days d = series.local_day(i);
      if (d < from || d > to) continue;
      DayData& day = days[static_cast<std::size_t>((d - lo).count())];
      if (day.first_line == 0) day.first_line = series.lines[i], day.hours.assign(24, 0.0);
      any = true;
      const double v = series.values[i];
      if (std::isnan(v)) continue;
      ++day.values;
      const double e = v * kwh_per_value;
      day.energy += e;
      day.hours[static_cast<std::size_t>(floor_mod(series.local_seconds[i], kSecondsPerDay) / kSecondsPerHour)] += e;
    }
    if (!any)
      throw Error(fmt::format("{}: no data in the date range {}; the series covers {}..{}", series.source, range,
                              format_date(ymd(first)), format_date(ymd(last))));
  }

  // Why day d cannot be used, or "" if it is complete.
  std::string incomplete(local_days d) const {
    if (d < from || d > to) return fmt::format("{} is outside the date range {}", format_date(ymd(d)), range);
    const DayData* day = day_at(d);
    const int values = day ? day->values : 0;
    if (values == per_day) return "";
    return fmt::format("{} has {} of {} values", format_date(ymd(d)), values, per_day);
  }
  bool has_rows(local_days d) const {
    const DayData* day = day_at(d);
    return day && day->first_line != 0;
  }
  // The last day of the run of days without a row that starts at d (at most `to`).
  local_days rowless_until(local_days d) const {
    for (local_days next = std::max(d + std::chrono::days(1), lo); next <= std::min(to, hi);
         next += std::chrono::days(1))
      if (has_rows(next)) return next - std::chrono::days(1);
    return to;
  }
  // A run of days without a row, d..end, as one skipped item (a single day as before).
  SkippedItem rowless_item(local_days d, local_days end) const {
    if (end == d) return SkippedItem{format_date(ymd(d)), incomplete(d)};
    const std::string days_label = format_date(ymd(d)) + ".." + format_date(ymd(end));
    return SkippedItem{days_label, fmt::format("{}: no rows ({} days; the series covers {}..{})", days_label,
                                               (end - d).count() + 1, format_date(ymd(first)), format_date(ymd(last)))};
  }
  [[noreturn]] void fail(local_days d, const std::string& why) const {
    const DayData* day = day_at(d);
    const std::string where =
        day && day->first_line ? fmt::format("{}:{}", series.source, day->first_line) : series.source;
    throw Error(
        fmt::format("{}: {} (a day needs a value at every {}-minute step); leave out incomplete replicates "
                    "with `incomplete=skip`, or choose another date range",
                    where, why, step / 60));
  }

  /// month-days: a replicate per month, its days 1..n the stages.
  void month_days(ReplicateMatrix& m) const {
    const int n = options.days.value_or(7);
    for (int t = 1; t <= n; ++t) m.stage_labels.push_back(fmt::format("day {}", t));
    const std::chrono::year_month_day a = ymd(from), b = ymd(to);
    for (std::chrono::year_month ym = a.year() / a.month(); ym <= b.year() / b.month(); ym += std::chrono::months(1)) {
      const std::chrono::year_month_day first_day = ym / std::chrono::day(1);
      // Months whose days 1..n have no row, before or after the series: one skipped run.
      const local_days day1 = local(first_day), day_n = day1 + std::chrono::days(n - 1);
      if (options.incomplete == IncompleteRule::Skip && (day_n < lo || day1 > hi)) {
        std::chrono::year_month end = ym;
        while (end < b.year() / b.month()) {
          const local_days next = local((end + std::chrono::months(1)) / std::chrono::day(1));
          if (!(next + std::chrono::days(n - 1) < lo || next > hi)) break;
          end += std::chrono::months(1);
        }
        if (end == ym) {
          m.skipped.push_back({month_label(first_day), incomplete(day1)});
        } else {
          const std::string months = month_label(first_day) + ".." + month_label(end / std::chrono::day(1));
          m.skipped.push_back(
              {months, fmt::format("{}: no rows in days 1..{} ({} months; the series covers {}..{})", months, n,
                                   (end - ym).count() + 1, format_date(ymd(first)), format_date(ymd(last)))});
        }
        ym = end;
        continue;
      }
      std::vector<double> row;
      std::string why;
      for (int t = 0; t < n && why.empty(); ++t) {
        const local_days d = local(first_day) + std::chrono::days(t);
        why = incomplete(d);
        if (!why.empty() && options.incomplete == IncompleteRule::Error && d >= from && d <= to) fail(d, why);
        if (why.empty()) row.push_back(day_at(d)->energy);
      }
      if (why.empty()) {
        m.replicate_labels.push_back(month_label(first_day));
        m.values.push_back(std::move(row));
      } else {
        m.skipped.push_back({month_label(first_day), why});
      }
    }
  }

  /// day-hours: a replicate per day, its hours the stages.
  void day_hours(ReplicateMatrix& m) const {
    for (int h = 0; h < 24; ++h) m.stage_labels.push_back(fmt::format("{:02}:00", h));
    for (local_days d = from; d <= to; d += std::chrono::days(1)) {
      if (options.days && static_cast<unsigned>(ymd(d).day()) > static_cast<unsigned>(*options.days)) continue;
      const std::string why = incomplete(d);
      if (!why.empty() && options.incomplete == IncompleteRule::Error) fail(d, why);
      if (why.empty()) {
        m.replicate_labels.push_back(format_date(ymd(d)));
        m.values.push_back(day_at(d)->hours);
      } else if (!has_rows(d)) {
        const local_days end = rowless_until(d);
        m.skipped.push_back(rowless_item(d, end));
        d = end;
      } else {
        m.skipped.push_back({format_date(ymd(d)), why});
      }
    }
  }
};

}  // namespace

std::string layout_name(ReplicateLayout layout) {
  return layout == ReplicateLayout::MonthDays ? "month-days" : "day-hours";
}

ReplicateMatrix aggregate_replicates(const TimeSeries& series, const AggregationOptions& options) {
  using std::chrono::local_days;
  if (!std::isfinite(options.scale) || options.scale <= 0)
    throw SettingsError("scale", fmt::format("value {} is not allowed, must be a finite number > 0", options.scale));
  const bool month_days = options.layout == ReplicateLayout::MonthDays;
  if (options.days && (*options.days < 1 || *options.days > kMaxMonthDays))
    throw SettingsError("days", fmt::format("value {} is out of range, must be in 1..{} (days every month has)",
                                            *options.days, kMaxMonthDays));
  DaysOfRange r(series, options);
  const std::int64_t step = r.step = regular_step(series);
  if (!month_days && kSecondsPerHour % step != 0)
    throw Error(fmt::format("{}: the rows are {} min apart; the day-hours layout needs a step that divides an hour",
                            series.source, step / 60));
  r.per_day = static_cast<int>(kSecondsPerDay / step);
  const double kwh_per_value = static_cast<double>(step) / 3600.0 / 1000.0 * options.scale;

  const local_days first = r.first = series.local_day(0), last = r.last = series.local_day(series.rows() - 1);
  const local_days from = r.from = options.from ? local(*options.from) : first;
  const local_days to = r.to = options.to ? local(*options.to) : last;
  const std::string range = r.range = fmt::format("{}..{}", format_date(ymd(from)), format_date(ymd(to)));
  if (from > to) throw SettingsError("from", fmt::format("the date range {} is empty: `from` is after `to`", range));

  r.read(kwh_per_value);

  ReplicateMatrix m;
  m.layout = options.layout;
  m.from = format_date(ymd(from));
  m.to = format_date(ymd(to));
  m.step_minutes = static_cast<double>(step) / 60.0;
  m.scale = options.scale;
  if (month_days)
    r.month_days(m);
  else
    r.day_hours(m);
  if (m.values.empty())
    throw Error(fmt::format(
        "{}: no complete replicate ({} layout) in the date range {}{}", series.source, layout_name(options.layout),
        range, m.skipped.empty() ? "" : fmt::format("; {} skipped, first: {}", m.skipped.size(), m.skipped[0].reason)));
  // A huge `scale` overflows the energies (inf), and the chain built from them would then be
  // refused with the opposite advice; the limit keeps squares and payoffs finite.
  constexpr double kMaxEnergy = 1e100;
  for (const std::vector<double>& row : m.values)
    for (const double v : row)
      if (!(std::abs(v) <= kMaxEnergy))
        throw SettingsError("scale", fmt::format("value {:g} makes a replicate's energy {:g}, more than the limit of "
                                                 "{:g}; give a smaller scale",
                                                 options.scale, v, kMaxEnergy));
  return m;
}

}  // namespace smg
