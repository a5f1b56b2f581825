#include "smg/results/demand_response_files.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include "smg/results/atomic_file.hpp"

namespace smg {
namespace {

Json optional_number(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

}  // namespace

Json indicators_json(const app::TariffIndicators& tariff) {
  const DemandResponseIndicators& r = tariff.indicators;
  Json bills = Json::array();
  for (const GroupBill& b : r.bills)
    bills.push_back(Json{{"group", b.group}, {"users", b.users}, {"total", b.total}, {"per_user", b.per_user()}});
  Json out{{"tariff", tariff.tariff},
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
           {"controllable_energy_standard_error", optional_number(r.controllable_standard_error)},
           {"bills", std::move(bills)}};
  if (tariff.optimum) {
    const app::TariffOptimum& o = *tariff.optimum;
    Json blocks = Json::array();
    for (std::size_t j = 0; j < o.blocks.size(); ++j)
      blocks.push_back(Json{{"first_stage", o.blocks[j].first_stage},
                            {"last_stage", o.blocks[j].last_stage},
                            {"price", o.blocks[j].price},
                            {"breakpoint", o.breakpoints[j]},
                            {"supremum", o.block_supremum[j]}});
    out["optimum"] = Json{{"supremum", o.supremum},
                          {"attained", o.attained},
                          {"price_low", 0.0},
                          {"price_high", o.price_high},
                          {"blocks", std::move(blocks)},
                          {"tie_rule", o.tie_rule}};
  }
  return out;
}

void write_demand_response_files(const std::filesystem::path& dir, const std::vector<app::TariffIndicators>& tariffs,
                                 const app::DemandResponse* demand_response, const Json& metadata) {
  ensure_directory(dir);
  Json doc{{"metadata", metadata}};
  if (demand_response)
    doc["flat_price"] = Json{{"value", demand_response->flat_price},
                             {"rule", demand_response->flat_price_given ? "scenario" : "revenue-neutral"}};
  Json list = Json::array();
  for (const app::TariffIndicators& t : tariffs) list.push_back(indicators_json(t));
  doc["tariffs"] = std::move(list);
  write_file_atomically(dir / "indicators.json", doc.dump(2) + "\n");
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
