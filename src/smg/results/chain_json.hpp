#pragma once
// Writers for `smg chain estimate`: JSON, a [renewables] TOML table that pastes into a
// scenario file as is, and a readable table. Key names are part of the interface
// (docs/renewable-chain.md).

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "smg/renewables/chain_estimation.hpp"
#include "smg/renewables/replicate_matrix.hpp"
#include "smg/renewables/time_series.hpp"

namespace smg {

/// Everything an estimate report shows: the series read, ζ, and the estimate.
struct ChainEstimationReport {
  const TimeSeries& series;
  const ReplicateMatrix& zeta;
  const ChainEstimate& estimate;
};

/// JSON: series (file, rows, blanks, clipped_negatives, …), layout, from, to, stages, forecast,
/// levels, counts, transition (rows in the order of levels; one matrix, or one per step when
/// per_stage), initial, replicates [{label, values}], skipped [{label, reason}].
/// `metadata`: results/metadata.hpp chain_metadata, first in the document.
/// Built in memory (Python, tests); `smg chain estimate` streams it (write_chain_json).
nlohmann::ordered_json chain_json(const ChainEstimationReport& report, const nlohmann::ordered_json& metadata);
/// chain_json's document streamed to `out`: the bytes of its dump(2) (no final newline), without
/// the document in memory, however many stages and levels it has.
void write_chain_json(std::ostream& out, const ChainEstimationReport& report, const nlohmann::ordered_json& metadata);

/// "[renewables]" with forecast, initial, levels, transition (exact fractions "count/total" as
/// strings), preceded by comments saying where it came from, in toml++'s layout; the transition
/// matrices (levels² per step) written row by row. chain_toml is the same text as a string (Python).
void write_chain_toml(std::ostream& out, const ChainEstimationReport& report);
std::string chain_toml(const ChainEstimationReport& report);

/// The human-readable summary, written row by row (a row per stage, one per level of each
/// transition matrix); chain_table is the same text as a string (Python).
void write_chain_table(std::ostream& out, const ChainEstimationReport& report);
std::string chain_table(const ChainEstimationReport& report);

}  // namespace smg
