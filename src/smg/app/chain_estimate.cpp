#include "smg/app/chain_estimate.hpp"

#include "smg/util/error.hpp"

namespace smg::app {
namespace {

/// The value of `field`, one of `allowed`; throws SettingsError otherwise.
void require_member(const std::string& field, const std::string& value, std::initializer_list<const char*> allowed) {
  std::string list;
  for (const char* a : allowed) {
    if (value == a) return;
    list += (list.empty() ? "" : ", ") + std::string(a);
  }
  throw SettingsError(field, fmt::format("\"{}\" is not known, must be one of {}", value, list));
}

std::chrono::year_month_day date(const std::string& text, const std::string& field) {
  try {
    return parse_date(text, field);
  } catch (const Error& e) {
    throw SettingsError(field, e.detail());
  }
}

}  // namespace

void ChainEstimateSettings::validate() const {
  require_member("layout", layout, {"month-days", "day-hours"});
  require_member("initial", initial, {"uniform", "empirical"});
  require_member("incomplete", incomplete, {"skip", "error"});
  require_member("empty_rows", empty_rows, {"error", "stay"});
  if (levels && auto_levels) throw SettingsError("levels", "and `auto_levels` exclude each other; give one of them");
  if (from) (void)date(*from, "from");
  if (to) (void)date(*to, "to");
}

AggregationOptions ChainEstimateSettings::aggregation() const {
  AggregationOptions a;
  a.layout = layout == "day-hours" ? ReplicateLayout::DayHours : ReplicateLayout::MonthDays;
  if (from) a.from = date(*from, "from");
  if (to) a.to = date(*to, "to");
  a.days = days;
  a.scale = scale;
  a.incomplete = incomplete == "error" ? IncompleteRule::Error : IncompleteRule::Skip;
  return a;
}

ChainEstimationOptions ChainEstimateSettings::estimation() const {
  ChainEstimationOptions e;
  if (levels) e.levels = *levels;
  if (auto_levels) e.auto_levels = *auto_levels;
  e.round_levels = round_levels;
  e.per_stage = per_stage;
  e.nonnegative_energy = nonnegative;
  e.smoothing = smoothing;
  e.empirical_initial = initial == "empirical";
  e.fill_empty_rows = empty_rows == "stay";
  return e;
}

ChainEstimateResult estimate_chain(TimeSeries series, const ChainEstimateSettings& settings) {
  settings.validate();
  ReplicateMatrix zeta = aggregate_replicates(series, settings.aggregation());
  ChainEstimate estimate;
  try {
    estimate = smg::estimate_chain(zeta, settings.estimation());
  } catch (const SettingsError&) {
    throw;
  } catch (const Error& e) {
    // A transition row without observations: a property of the data (the message says what helps).
    if (e.key() == "transition") throw Error(fmt::format("{}: {}", series.source, e.detail()));
    throw;
  }
  RenewableChain chain;
  try {
    chain = to_renewable_chain(estimate);
  } catch (const Error& e) {
    // A reachable e = ê + ω < 0 (a night stage of ê = 0 and a level below 0): with `nonnegative`
    // (each replicate's nearest level keeping ê + ω ≥ 0), `per_stage`, `empty_rows=stay` and
    // `initial=empirical` each stage reaches only the levels observed there, none below −ê;
    // `smoothing` reaches every level. A larger `scale` helps only levels given as numbers,
    // which do not scale with it: the forecast and the automatic levels both do, so e keeps its
    // sign (issue 25.6: the advice was "a larger `scale`" for automatic levels too).
    const bool negative = e.key().starts_with("renewables.forecast");
    std::string advice = "choose other levels";
    if (negative) {
      std::string missing;
      const auto need = [&missing](bool given, const char* what) {
        if (!given) missing += (missing.empty() ? "" : ", ") + std::string(what);
      };
      need(settings.nonnegative, "`nonnegative`");
      need(settings.per_stage, "`per_stage`");
      need(settings.empty_rows == "stay", "`empty_rows=stay`");
      need(settings.initial == "empirical", "`initial=empirical`");
      if (settings.smoothing) missing += std::string(missing.empty() ? "" : ", ") + "no `smoothing`";
      if (!missing.empty())
        advice = fmt::format(
            "give {} (each stage then reaches only the levels observed there, all keeping ê + ω ≥ "
            "0), or other levels",
            missing);
      if (settings.levels) advice += ", or a larger `scale` (the levels given do not scale with it)";
    }
    throw Error(fmt::format("{}: the estimated chain is not valid: {}; {}", series.source, e.what(), advice));
  }
  return {std::move(series), std::move(zeta), std::move(estimate), std::move(chain)};
}

}  // namespace smg::app
