// Reading and estimating the whole shipped PVDAQ series (issue 4: target well under 1 s).
#include <benchmark/benchmark.h>

#include <string>

#include "smg/renewables/chain_estimation.hpp"
#include "smg/renewables/replicate_matrix.hpp"
#include "smg/renewables/time_series.hpp"

namespace {

const std::string kFile = SMG_SOURCE_DIR "/data/pvdaq/pvdaq_system50_ac_power.csv";

void BM_ChainReadCsv(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(smg::read_time_series(kFile, {"measured_on", "ac_power_2"}).rows());
}
BENCHMARK(BM_ChainReadCsv)->Unit(benchmark::kMillisecond);

/// The whole file end to end: read, aggregate (every month / every day), estimate.
void BM_ChainReadAndEstimate(benchmark::State& state) {
  const auto layout = state.range(0) == 0 ? smg::ReplicateLayout::MonthDays : smg::ReplicateLayout::DayHours;
  for (auto _ : state) {
    const smg::TimeSeries series = smg::read_time_series(kFile, {"measured_on", "ac_power_2"});
    smg::AggregationOptions a;
    a.layout = layout;
    smg::ChainEstimationOptions o;
    o.smoothing = 1;
    o.per_stage = true;
    benchmark::DoNotOptimize(smg::estimate_chain(smg::aggregate_replicates(series, a), o).forecast.data());
  }
}
BENCHMARK(BM_ChainReadAndEstimate)->Arg(0)->Arg(1)->ArgName("day_hours")->Unit(benchmark::kMillisecond);

}  // namespace
