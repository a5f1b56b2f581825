#pragma once
// The demand-response files of `smg report` (docs/output-format.md), in DIR/demand_response/:
//   indicators.json  metadata, the flat price and how it was set, and per tariff (rtp,
//                    rtp_best, flat, learned) the indicators of leader/indicators.hpp
//   load_curves.csv  tariff,t,expected_demand,expected_price,expected_renewable (long format)
//   demand_curve.csv price,total_demand: the users' total demand under a flat price
// Each written atomically.

#include <filesystem>
#include <vector>

#include "smg/app/report.hpp"
#include "smg/results/json_writer.hpp"
#include "smg/results/metadata.hpp"

namespace smg {

/// The indicators of one tariff as JSON (null for what is not known; peak_stage 1-based).
Json indicators_json(const app::TariffIndicators& tariff);
/// The same document streamed (a document streaming several tariffs: price.json's comparison).
void write_indicators(JsonWriter& sink, const app::TariffIndicators& tariff);
void write_indicators(JsonBuilder& sink, const app::TariffIndicators& tariff);

/// `demand_response` may be null (no baseline): then only the indicators are written.
void write_demand_response_files(const std::filesystem::path& dir, const std::vector<app::TariffIndicators>& tariffs,
                                 const app::DemandResponse* demand_response, const Json& metadata);

}  // namespace smg
