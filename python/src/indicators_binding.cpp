// The demand-response indicators of results (leader/indicators.hpp), as `smg report` writes them
// in demand_response/indicators.json: Solution.indicators(), Evaluation.indicators(),
// Solution.flat_baseline() (leader/flat_tariff.hpp). The numbers are the library's, converted
// through the report's own indicators_json, so they equal the file's bit for bit.
#include <pybind11/stl.h>

#include <numeric>
#include <optional>

#include "bindings.hpp"
#include "smg/leader/flat_tariff.hpp"
#include "smg/leader/indicators.hpp"
#include "smg/results/demand_response_files.hpp"

namespace smg::python {
namespace {

std::string prices(const PricingRule& p) {
  return p.family == PriceRuleFamily::Study ? fmt::format("α = {:g}, β = {:g}", p.alpha, p.beta) : p.summary();
}

template <class V>
double sum(const V& v) {
  return std::accumulate(v.begin(), v.end(), 0.0);
}

}  // namespace

py::dict indicators_dict(const std::string& tariff, const std::string& label, const DemandResponseIndicators& r) {
  // JSON text parsed by Python's json: doubles are written shortest-round-trip, so nothing changes.
  py::dict d = py::module_::import("json").attr("loads")(indicators_json({tariff, label, r}).dump());
  d["expected_demand"] = py::array(py::cast(r.expected_demand));
  d["expected_price"] = py::array(py::cast(r.expected_price));
  d["expected_renewable"] = py::array(py::cast(r.expected_renewable));
  return d;
}

py::dict indicators_dict(const app::TariffIndicators& t) {
  py::dict d = py::module_::import("json").attr("loads")(indicators_json(t).dump());
  d["expected_demand"] = py::array(py::cast(t.indicators.expected_demand));
  d["expected_price"] = py::array(py::cast(t.indicators.expected_price));
  d["expected_renewable"] = py::array(py::cast(t.indicators.expected_renewable));
  return d;
}

py::dict solution_indicators(const Solution& s, const std::string& tariff, std::optional<std::string> label) {
  const DemandGameSolution& d = *s.data;
  DemandResponseIndicators r = demand_response_indicators(d.outcomes, d.stages, s.scenario->leader, sum(d.values));
  r.bills = group_bills(s.scenario->users, d);
  return indicators_dict(tariff, label ? *label : "real-time pricing at " + prices(d.pricing), r);
}

py::dict evaluation_indicators(const Evaluation& e, const std::string& tariff, const std::string& label) {
  std::vector<double> counts;  // users per class, as the report counts them
  for (std::size_t i = 0; i < e.game->classes(); ++i) counts.push_back(e.game->weight(i));
  DemandResponseIndicators r = demand_response_indicators(*e.data, e.game->stages(), counts);
  if (e.scenario) r.bills = group_bills(e.scenario->users, e.game->user_classes(), e.data->bills);
  return indicators_dict(tariff, label, r);
}

py::dict flat_baseline(const Solution& s, std::optional<double> price) {
  const Scenario& scenario = *s.scenario;
  const DemandGameSolution& eq = *s.data;
  const bool given = price.has_value() || scenario.baseline_flat_price.has_value();
  const char* rule = price ? "argument" : scenario.baseline_flat_price ? "scenario" : "revenue-neutral";
  const double p = price                          ? *price
                   : scenario.baseline_flat_price ? *scenario.baseline_flat_price
                                                  : revenue_neutral_flat_price(eq.outcomes);
  const FlatTariffResponse flat = flat_tariff_response(scenario, p);
  const std::string label = fmt::format("flat tariff at {:.6g} ({})", p,
                                        price   ? "given"
                                        : given ? "the scenario's [baseline] flat_price"
                                                : "revenue-neutral");
  py::dict d;
  d["flat_price"] = py::dict(py::arg("value") = p, py::arg("rule") = rule);
  DemandResponseIndicators r = demand_response_indicators(flat.outcomes, eq.stages, scenario.leader, sum(flat.values));
  r.bills = group_bills(scenario.users, flat, eq.stages);
  d["indicators"] = indicators_dict("flat", label, r);
  d["demands"] = py::array(py::cast(flat.demands));
  d["values"] = py::array(py::cast(flat.values));
  return d;
}

}  // namespace smg::python
