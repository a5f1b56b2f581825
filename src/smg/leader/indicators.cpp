#include "smg/leader/indicators.hpp"

#include <algorithm>
#include <numeric>

#include "smg/leader/leader_payoff.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

/// The load curve's peak, average and PAR, once expected_demand is filled.
void summarise_load_curve(DemandResponseIndicators& r) {
  const auto peak = std::max_element(r.expected_demand.begin(), r.expected_demand.end());
  r.peak_demand = *peak;
  r.peak_stage = static_cast<int>(peak - r.expected_demand.begin());
  r.energy = std::accumulate(r.expected_demand.begin(), r.expected_demand.end(), 0.0);
  r.average_demand = r.energy / static_cast<double>(r.expected_demand.size());
  if (r.average_demand > 0) r.peak_to_average = r.peak_demand / r.average_demand;
}

DemandResponseIndicators per_stage(int stages) {
  SMG_CHECK(stages > 0, "stages = {}", stages);
  DemandResponseIndicators r;
  r.expected_demand.assign(static_cast<std::size_t>(stages), 0.0);
  r.expected_price.assign(static_cast<std::size_t>(stages), 0.0);
  r.expected_renewable.assign(static_cast<std::size_t>(stages), 0.0);
  return r;
}

}  // namespace

DemandResponseIndicators demand_response_indicators(const std::vector<StageOutcome>& outcomes, int stages,
                                                    const std::optional<LeaderCosts>& costs,
                                                    std::optional<double> users_value) {
  DemandResponseIndicators r = per_stage(stages);
  double revenue = 0, surplus = 0, controllable = 0;
  for (const StageOutcome& o : outcomes) {
    SMG_CHECK(o.t >= 0 && o.t < stages, "stage {} of {}", o.t, stages);
    const auto t = static_cast<std::size_t>(o.t);
    r.expected_demand[t] += o.probability * o.total_demand;
    r.expected_price[t] += o.probability * o.price;
    r.expected_renewable[t] += o.probability * o.e;
    revenue += o.probability * o.price * o.total_demand;
    surplus += o.probability * std::max(o.e - o.total_demand, 0.0);
    controllable += o.probability * std::max(o.total_demand - o.e, 0.0);
  }
  summarise_load_curve(r);
  r.revenue = revenue;
  if (r.energy > 0) r.average_price = revenue / r.energy;
  if (costs) r.leader_payoff = expected_leader_payoff(*costs, outcomes);
  r.users_value = users_value;
  r.surplus_renewable = surplus;
  r.controllable_energy = controllable;
  r.demand_spread = 0;
  return r;
}

DemandResponseIndicators demand_response_indicators(const ProfileEvaluation& evaluation, int stages,
                                                    const std::vector<double>& counts) {
  SMG_CHECK_EQ(counts.size(), evaluation.values.size());
  DemandResponseIndicators r = per_stage(stages);
  for (const StageExpectation& s : evaluation.stages) {
    SMG_CHECK(s.t >= 0 && s.t < stages, "stage {} of {}", s.t, stages);
    const auto t = static_cast<std::size_t>(s.t);
    r.expected_demand[t] += s.probability * s.total_demand;
    r.expected_price[t] += s.probability * s.price;
    r.expected_renewable[t] += s.probability * s.e;
  }
  summarise_load_curve(r);
  r.leader_payoff = evaluation.leader_payoff;
  r.users_value = std::inner_product(counts.begin(), counts.end(), evaluation.values.begin(), 0.0);
  const SalesTotals& sales = evaluation.sales;
  r.revenue = sales.revenue;
  if (r.energy > 0) r.average_price = sales.revenue / r.energy;
  r.surplus_renewable = sales.surplus;
  r.controllable_energy = sales.controllable;
  r.demand_spread = sales.spread;
  if (const auto& se = evaluation.sales_standard_errors) {
    r.revenue_standard_error = se->revenue;
    r.surplus_standard_error = se->surplus;
    r.controllable_standard_error = se->controllable;
  }
  return r;
}

}  // namespace smg
