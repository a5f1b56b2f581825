#include "smg/results/demand_response_files.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "smg/results/atomic_file.hpp"
#include "smg/results/json_writer.hpp"

namespace smg {
namespace {

Json optional_number(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

/// The optimum of a tariff searched exactly (its blocks: a few per horizon).
Json optimum_json(const app::TariffOptimum& o) {
  Json blocks = Json::array();
  for (std::size_t j = 0; j < o.blocks.size(); ++j)
    blocks.push_back(Json{{"first_stage", o.blocks[j].first_stage},
                          {"last_stage", o.blocks[j].last_stage},
                          {"price", o.blocks[j].price},
                          {"breakpoint", o.breakpoints[j]},
                          {"supremum", o.block_supremum[j]}});
  return Json{{"supremum", o.supremum},     {"attained", o.attained},      {"price_low", 0.0},
              {"price_high", o.price_high}, {"blocks", std::move(blocks)}, {"tie_rule", o.tie_rule}};
}

/// The indicators of one tariff as calls on `sink` (results/json_writer.hpp): the bills, one per
/// class or group, one by one.
template <class Sink>
void describe_indicators(Sink& sink, const app::TariffIndicators& tariff) {
  const DemandResponseIndicators& r = tariff.indicators;
  const Json head{{"tariff", tariff.tariff},
                  {"label", tariff.label},
                  {"peak_demand", r.peak_demand},
                  {"peak_stage", r.peak_stage + 1},
                  {"average_demand", r.average_demand},
                  {"peak_to_average", optional_number(r.peak_to_average)},
                  {"energy", r.energy},
                  {"revenue", optional_number(r.revenue)},
                  {"average_price", optional_number(r.average_price)},
                  {"leader_payoff", optional_number(r.leader_payoff)},
                  {"users_value", optional_number(r.users_value)},
                  {"surplus_renewable", optional_number(r.surplus_renewable)},
                  {"controllable_energy", optional_number(r.controllable_energy)},
                  {"demand_spread", optional_number(r.demand_spread)},
                  {"revenue_standard_error", optional_number(r.revenue_standard_error)},
                  {"surplus_renewable_standard_error", optional_number(r.surplus_standard_error)},
                  {"controllable_energy_standard_error", optional_number(r.controllable_standard_error)}};
  sink.begin_object();
  for (auto it = head.begin(); it != head.end(); ++it) {
    sink.key(it.key());
    sink.value(it.value());
  }
  sink.key("bills");
  sink.begin_array();
  for (const GroupBill& b : r.bills)
    sink.value(Json{{"group", b.group}, {"users", b.users}, {"total", b.total}, {"per_user", b.per_user()}});
  sink.end_array();
  if (tariff.optimum) {
    sink.key("optimum");
    sink.value(optimum_json(*tariff.optimum));
  }
  sink.end_object();
}

/// indicators.json as calls on `sink`.
template <class Sink>
void describe_indicators_file(Sink& sink, const std::vector<app::TariffIndicators>& tariffs,
                              const app::DemandResponse* demand_response, const Json& metadata) {
  sink.begin_object();
  sink.key("metadata");
  sink.value(metadata);
  if (demand_response) {
    sink.key("flat_price");
    sink.value(Json{{"value", demand_response->flat_price},
                    {"rule", demand_response->flat_price_given ? "scenario" : "revenue-neutral"}});
  }
  sink.key("tariffs");
  sink.begin_array();
  for (const app::TariffIndicators& t : tariffs) describe_indicators(sink, t);
  sink.end_array();
  sink.end_object();
}

}  // namespace

Json indicators_json(const app::TariffIndicators& tariff) {
  JsonBuilder doc;
  describe_indicators(doc, tariff);
  return std::move(doc.result());
}

void write_indicators(JsonWriter& sink, const app::TariffIndicators& tariff) { describe_indicators(sink, tariff); }
void write_indicators(JsonBuilder& sink, const app::TariffIndicators& tariff) { describe_indicators(sink, tariff); }

void write_demand_response_files(const std::filesystem::path& dir, const std::vector<app::TariffIndicators>& tariffs,
                                 const app::DemandResponse* demand_response, const Json& metadata) {
  ensure_directory(dir);
  write_file_atomically(dir / "indicators.json", [&](std::ostream& out) {  // streamed, bill by bill
    JsonWriter sink(out, 2);
    describe_indicators_file(sink, tariffs, demand_response, metadata);
    out << '\n';
  });
  write_file_atomically(dir / "load_curves.csv", [&](std::ostream& out) {
    fmt::print(out, "tariff,t,expected_demand,expected_price,expected_renewable\n");
    for (const app::TariffIndicators& t : tariffs)
      for (std::size_t k = 0; k < t.indicators.expected_demand.size(); ++k)
        fmt::print(out, "{},{},{},{},{}\n", t.tariff, k + 1, t.indicators.expected_demand[k],
                   t.indicators.expected_price[k], t.indicators.expected_renewable[k]);
  });
  if (demand_response)
    write_file_atomically(dir / "demand_curve.csv", [&](std::ostream& out) {
      fmt::print(out, "price,total_demand\n");
      for (std::size_t k = 0; k < demand_response->curve_prices.size(); ++k)
        fmt::print(out, "{},{}\n", demand_response->curve_prices[k], demand_response->curve_demand[k]);
    });
}

}  // namespace smg
