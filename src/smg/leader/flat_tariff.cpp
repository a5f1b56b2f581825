#include "smg/leader/flat_tariff.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "smg/util/error.hpp"

namespace smg {
namespace {

// d_i(p̄) of the rule in the header.
std::int32_t flat_demand(const Population& users, std::size_t i, double price) {
  return users.theta[i] > price ? users.dmax[i] : users.dmin[i];
}

void check_price(double price) {
  if (!(std::isfinite(price) && price > 0))
    throw Error("baseline.flat_price", fmt::format("value {} is not allowed, a flat price must be > 0", price));
}

}  // namespace

double revenue_neutral_flat_price(const std::vector<StageOutcome>& outcomes) {
  double revenue = 0, energy = 0;
  for (const StageOutcome& o : outcomes) {
    revenue += o.probability * o.price * o.total_demand;
    energy += o.probability * o.total_demand;
  }
  if (!(energy > 0))
    throw Error(
        "the users buy nothing at the scenario's prices, so no flat price brings the same revenue; give one as "
        "[baseline] flat_price");
  return revenue / energy;
}

FlatTariffResponse flat_tariff_response(const Scenario& scenario, double price) {
  check_price(price);
  const Population& users = scenario.users;
  users.require_linear_utility("the flat-tariff baseline");
  const RenewableChain& chain = scenario.chain;
  FlatTariffResponse r;
  r.price = price;
  r.demands.resize(users.size());
  r.values.resize(users.size());
  double total = 0;
  for (std::size_t i = 0; i < users.size(); ++i) {
    r.demands[i] = flat_demand(users, i, price);
    r.values[i] = chain.stages() * (users.theta[i] - price) * r.demands[i];
    total += r.demands[i];
  }
  const std::vector<double> reach = chain.reach_probabilities();
  for (int t = 0; t < chain.stages(); ++t)
    for (int l = 0; l < chain.levels(); ++l) {
      StageOutcome o;
      o.t = t;
      o.level = l;
      o.omega = chain.level(l);
      o.e = chain.energy(t, l);
      o.probability = reach[static_cast<std::size_t>(t * chain.levels() + l)];
      o.a = 0;
      o.b = price;
      o.total_demand = total;
      o.price = price;
      o.controllable = total - o.e;
      r.outcomes.push_back(o);
    }
  return r;
}

std::vector<double> flat_tariff_demand_curve(const Population& users, const std::vector<double>& prices) {
  users.require_linear_utility("the flat-tariff demand curve");
  // D(p) = Σ_i dmin_i + Σ_{θ_i > p} (dmax_i − dmin_i): sort by θ, sum the extras from the top.
  std::vector<std::size_t> order(users.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return users.theta[a] < users.theta[b]; });
  std::vector<double> theta(users.size()), above(users.size() + 1, 0.0);  // above[k] = Σ_{j ≥ k} extra
  double base = 0;
  for (std::size_t k = users.size(); k-- > 0;) {
    const std::size_t i = order[k];
    theta[k] = users.theta[i];
    above[k] = above[k + 1] + (users.dmax[i] - users.dmin[i]);
    base += users.dmin[i];
  }
  std::vector<double> out;
  out.reserve(prices.size());
  for (double p : prices) {
    const auto first_above = std::upper_bound(theta.begin(), theta.end(), p) - theta.begin();
    out.push_back(base + above[static_cast<std::size_t>(first_above)]);
  }
  return out;
}

}  // namespace smg
