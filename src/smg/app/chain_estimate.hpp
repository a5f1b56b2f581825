#pragma once
// smg chain estimate: the renewable chain estimated from a measured time series (docs/model.md 5.2):
// replicates × stages, forecast, error levels, transition counts and matrices.

#include <optional>
#include <string>
#include <vector>

#include "smg/renewables/chain_estimation.hpp"
#include "smg/renewables/renewable_chain.hpp"
#include "smg/renewables/replicate_matrix.hpp"
#include "smg/renewables/time_series.hpp"

namespace smg::app {

struct ChainEstimateSettings {
  /// "month-days": replicates = months, stages = days 1..N, value = daily energy;
  /// "day-hours": replicates = days, stages = 24 local hours, value = hourly energy.
  std::string layout = "month-days";
  std::optional<std::string> from, to;        ///< first and last local date used, YYYY-MM-DD (default: the series')
  std::optional<int> days;                    ///< month-days: stages per month (default 7); day-hours: days 1..N only
  double scale = 1;                           ///< multiplies every energy (kWh)
  std::optional<std::vector<double>> levels;  ///< error levels in matrix order (else automatic)
  std::optional<int> auto_levels;             ///< K automatic symmetric levels (default 3)
  double round_levels = 0;                    ///< round the automatic spacing to a multiple of this
  bool per_stage = false;                     ///< one matrix per step t → t+1
  bool nonnegative = false;                   ///< nearest level keeping ê + ω ≥ 0
  std::optional<double> smoothing;            ///< add-λ smoothing (λ > 0)
  std::string initial = "uniform";            ///< p¹: "uniform" or "empirical"
  std::string incomplete = "skip";            ///< a replicate with an incomplete day: "skip" or "error"
  std::string empty_rows = "error";           ///< without smoothing, an empty row: "error" or "stay"

  /// Throws SettingsError naming the field.
  void validate() const;
  AggregationOptions aggregation() const;
  ChainEstimationOptions estimation() const;
};

struct ChainEstimateResult {
  TimeSeries series;
  ReplicateMatrix replicates;
  ChainEstimate estimate;
  RenewableChain chain;  ///< the model's chain (rows sum to 1, e ≥ 0 checked)
};

/// Throws SettingsError on bad settings, smg::Error naming the series' source when the data
/// do not give a valid chain.
ChainEstimateResult estimate_chain(TimeSeries series, const ChainEstimateSettings& settings);

}  // namespace smg::app
