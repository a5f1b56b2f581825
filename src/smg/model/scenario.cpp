#include "smg/model/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "smg/util/error.hpp"

namespace smg {

std::string scenario_place(const Scenario& scenario, const std::string& key) {
  if (scenario.source.empty()) return "";
  const Population& u = scenario.users;
  for (std::size_t k = 0; k < u.group_keys.size() && k < u.group_lines.size(); ++k)
    if (u.group_lines[k] > 0 && (key == u.group_keys[k] || key.rfind(u.group_keys[k] + ".", 0) == 0))
      return fmt::format("{}:{}: ", scenario.source, u.group_lines[k]);
  return scenario.source + ": ";
}

void rethrow_at_scenario_place(const Scenario& scenario, const Error& e) {
  if (scenario.source.empty() || dynamic_cast<const InternalError*>(&e) != nullptr) throw;
  throw Error(scenario_place(scenario, e.key()) + e.what());
}

void validate_pricing_on_chain(const PricingRule& pricing, const RenewableChain& chain, std::size_t n,
                               const std::string& key) {
  pricing.validate();
  pricing.validate_shape(chain.stages(), chain.levels());
  if (pricing.family != PriceRuleFamily::Study && pricing.family != PriceRuleFamily::PerStage &&
      pricing.family != PriceRuleFamily::TwoTier)
    return;
  for (int t = 0; t < chain.stages(); ++t)
    for (int l = 0; l < chain.levels(); ++l) {
      const double e = chain.energy(t, l);
      const double gamma1 = pricing.gamma1_at(t), gamma2 = pricing.gamma2_at(t);
      if (static_cast<double>(n) * e + gamma1 <= 0)
        throw Error(key + ".gamma1", fmt::format("n·e + γ1 = {}·{} + {} ≤ 0 at stage {}, level {}; the price slope "
                                                 "α/(n·e + γ1) needs n·e + γ1 > 0",
                                                 n, e, gamma1, t + 1, chain.level(l)));
      if (e + gamma2 <= 0)
        throw Error(key + ".gamma2", fmt::format("e + γ2 = {} + {} ≤ 0 at stage {}, level {}; the price intercept "
                                                 "β/(e + γ2) needs e + γ2 > 0",
                                                 e, gamma2, t + 1, chain.level(l)));
    }
}

void validate_payoff_range(const PricingRule& pricing, const RenewableChain& chain, std::size_t n, double max_total,
                           double max_own, const LeaderCosts* leader, const std::string& key) {
  auto fail = [](const std::string& where, const std::string& what, double value, int t, double omega) {
    throw Error(where, fmt::format("{} reaches {:g} at stage {}, level {:g}, beyond the ±{:g} smg computes payoffs in; "
                                   "scale the units of prices, costs and θ down",
                                   what, value, t + 1, omega, kMaxPayoff));
  };
  for (int t = 0; t < chain.stages(); ++t)
    for (int l = 0; l < chain.levels(); ++l) {
      const double e = chain.energy(t, l);
      const StageCoefficients c = pricing.coefficients(t, l, e, n);
      const double price = pricing.price(max_total, t, l, e, n);  // P grows with D: its largest
      if (!(price * max_own <= kMaxPayoff))
        fail(key + (c.a * max_total >= c.b ? ".alpha" : ".beta"),
             fmt::format("the payment P·d at the largest demand (D = {:g}, d = {:g}, P = {:g})", max_total, max_own,
                         price),
             price * max_own, t, chain.level(l));
      if (!leader) continue;
      const double far = max_total + std::abs(e);
      if (!(price * max_total <= kMaxPayoff))
        fail(key + ".alpha", "the leader's revenue P·D", price * max_total, t, chain.level(l));
      if (!(leader->unit_cost * far <= kMaxPayoff))
        fail("leader.unit_cost", "the cost C·(D − e)", leader->unit_cost * far, t, chain.level(l));
      const double miss = far + std::abs(leader->target);
      if (!(0.5 * leader->penalty * miss * miss <= kMaxPayoff))
        fail("leader.penalty", "the penalty ½·k·(D − e − r0)²", 0.5 * leader->penalty * miss * miss, t, chain.level(l));
    }
}

void validate_payoff_range(const Scenario& scenario, const PricingRule& pricing, const std::string& key) {
  const Population& users = scenario.users;
  double max_total = 0, max_own = 0;
  for (std::size_t i = 0; i < users.size(); ++i) {
    max_total += users.dmax[i];
    max_own = std::max<double>(max_own, users.dmax[i]);
  }
  validate_payoff_range(pricing, scenario.chain, users.size(), max_total, max_own,
                        scenario.leader ? &*scenario.leader : nullptr, key);
}

void Scenario::validate() const {
  if (users.size() == 0) throw Error("users", "no users given; a scenario needs n ≥ 1");
  validate_pricing_on_chain(pricing, chain, users.size());
  for (const StoragePhysics& p : users.physics) {
    p.validate_stages("users", chain.stages());
    p.validate_generation("users", chain);
  }
  if (leader) leader->validate();
  if (grid && !pricing.searchable())
    throw Error("pricing.grid", fmt::format("is a grid over the (α, β) of the study or two-tier rule; [pricing] rule = "
                                            "\"{}\" has no (α, β) to search, remove [pricing.grid] or use rule = "
                                            "\"study\"",
                                            kPriceRuleFamilies.name(pricing.family)));
  if (grid) {
    for (const auto& [key, values] :
         {std::pair{"pricing.grid.alpha", &grid->alpha}, std::pair{"pricing.grid.beta", &grid->beta}}) {
      if (values->empty()) throw Error(key, "is empty, must list at least one value");
      for (std::size_t i = 0; i < values->size(); ++i) {
        PricingRule p = pricing;
        (std::string(key).ends_with("alpha") ? p.alpha : p.beta) = (*values)[i];
        try {
          p.validate();
        } catch (const Error& e) {
          throw Error(fmt::format("{}[{}]", key, i), e.detail());
        }
      }
    }
  }
  validate_payoff_range(*this, pricing);
  if (grid) {  // the price grows with α and β: the grid's largest ones bound every grid point
    PricingRule top = pricing;
    top.alpha = *std::max_element(grid->alpha.begin(), grid->alpha.end());
    top.beta = *std::max_element(grid->beta.begin(), grid->beta.end());
    validate_payoff_range(*this, top, "pricing.grid");
  }
  if (solver.method != "potential" && solver.method != "fip")
    throw Error("solver.method",
                fmt::format("value \"{}\" is not known, must be \"potential\" or \"fip\"", solver.method));
  if (!(solver.tolerance >= 0))
    throw Error("solver.tolerance", fmt::format("value {} is not allowed, must be ≥ 0", solver.tolerance));
  if (solver.max_iterations < 1)
    throw Error("solver.max_iterations", fmt::format("value {} is not allowed, must be ≥ 1", solver.max_iterations));
}

}  // namespace smg
