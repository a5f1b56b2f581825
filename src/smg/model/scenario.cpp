#include "smg/model/scenario.hpp"

#include "smg/model/error.hpp"

namespace smg {

void validate_pricing_on_chain(const PricingRule& pricing, const RenewableChain& chain, std::size_t n,
                               const std::string& key) {
  pricing.validate();
  for (int t = 0; t < chain.stages(); ++t)
    for (int l = 0; l < chain.levels(); ++l) {
      const double e = chain.energy(t, l);
      if (static_cast<double>(n) * e + pricing.gamma1 <= 0)
        throw Error(key + ".gamma1", fmt::format("n·e + γ1 = {}·{} + {} ≤ 0 at stage {}, level {}; the price slope "
                                                 "α/(n·e + γ1) needs n·e + γ1 > 0",
                                                 n, e, pricing.gamma1, t + 1, chain.level(l)));
      if (e + pricing.gamma2 <= 0)
        throw Error(key + ".gamma2", fmt::format("e + γ2 = {} + {} ≤ 0 at stage {}, level {}; the price intercept "
                                                 "β/(e + γ2) needs e + γ2 > 0",
                                                 e, pricing.gamma2, t + 1, chain.level(l)));
    }
}

void Scenario::validate() const {
  if (users.size() == 0) throw Error("users", "no users given; a scenario needs n ≥ 1");
  validate_pricing_on_chain(pricing, chain, users.size());
  for (const StoragePhysics& p : users.physics) p.validate_stages("users", chain.stages());
  if (leader) leader->validate();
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
  if (solver.method != "potential" && solver.method != "fip")
    throw Error("solver.method",
                fmt::format("value \"{}\" is not known, must be \"potential\" or \"fip\"", solver.method));
  if (!(solver.tolerance >= 0))
    throw Error("solver.tolerance", fmt::format("value {} is not allowed, must be ≥ 0", solver.tolerance));
  if (solver.max_iterations < 1)
    throw Error("solver.max_iterations", fmt::format("value {} is not allowed, must be ≥ 1", solver.max_iterations));
}

}  // namespace smg
