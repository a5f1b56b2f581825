#include "smg/leader/storage_flat_tariff.hpp"

#include <cmath>

#include <fmt/format.h>

#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/mdp_best_response.hpp"
#include "smg/util/error.hpp"

namespace smg {

PricingRule flat_tariff_rule(int stages, double price) {
  PricingRule rule;
  rule.family = PriceRuleFamily::TimeOfUse;
  rule.blocks = {TariffBlock{1, stages, price}};
  return rule;
}

StorageFlatTariff storage_flat_tariff_response(const Scenario& scenario, double price) {
  if (!(std::isfinite(price) && price > 0))
    throw Error("baseline.flat_price", fmt::format("value {} is not allowed, a flat price must be > 0", price));
  Scenario flat = scenario;
  flat.pricing = flat_tariff_rule(scenario.chain.stages(), price);
  const StorageGame game(flat);
  StorageFlatTariff r;
  r.price = price;
  // a = 0 at every stage game: the others' mean demand does not enter the MDP (0 here).
  const std::vector<double> beliefs(game.classes() * static_cast<std::size_t>(game.stages() * game.levels()), 0.0);
  r.values = mdp_best_responses(game, beliefs, r.policy);
  r.evaluation = evaluate_lattice(game, Policy::from_pure(game, r.policy));
  r.class_of = game.user_classes();
  return r;
}

double revenue_neutral_flat_price(const ProfileEvaluation& evaluation) {
  double energy = 0;
  for (const StageExpectation& s : evaluation.stages) energy += s.probability * s.total_demand;
  if (!(energy > 0))
    throw Error(
        "the users buy nothing at the scenario's prices, so no flat price brings the same revenue; give one as "
        "[baseline] flat_price");
  return evaluation.sales.revenue / energy;
}

}  // namespace smg
