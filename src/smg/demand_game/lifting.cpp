#include "smg/demand_game/lifting.hpp"

#include <algorithm>
#include <cmath>

#include "smg/util/error.hpp"

namespace smg {

bool has_storage(const Population& users) {
  for (std::int32_t b : users.bmax)
    if (b > 0) return true;
  return false;
}

void require_demand_game(const Population& users, const RenewableChain& chain) {
  users.require_linear_utility("the demand game G2");
  if (has_storage(users) || !users.physics.empty()) require_liftable(users, chain);
}

void require_demand_game(const Scenario& scenario) {
  try {
    require_demand_game(scenario.users, scenario.chain);
  } catch (const Error& e) {
    rethrow_at_scenario_place(scenario, e);  // a group's check: its [[users]] line
  }
}

std::int32_t whole_units(double g) {
  const double units = std::floor(g + StoragePhysics::kTolerance);
  // Scenario validation refuses own generation above kMaxUnits (validate_generation).
  SMG_CHECK(units >= 0 && units <= kMaxUnits, "own generation {} in whole units", g);
  return static_cast<std::int32_t>(units);
}

std::int32_t deliverable_units(const StoragePhysics& physics, std::int32_t b) {
  if (physics.ideal_storage()) return b;
  const double y = std::min(physics.discharge_efficiency * (1 - physics.standing_loss) * b, physics.discharge_limit);
  return static_cast<std::int32_t>(std::floor(y + StoragePhysics::kTolerance));
}

namespace {

// Per physics: the largest whole units of own generation over the stage games and, if some
// stage game's generation is not whole, the first such one.
struct GenerationUnits {
  std::int32_t largest = 0;
  int fractional_t = -1, fractional_l = -1;
  double fractional = 0;
};

GenerationUnits generation_units(const StoragePhysics& p, const RenewableChain& chain) {
  GenerationUnits u;
  if (!p.has_generation()) return u;
  for (int t = 0; t < chain.stages(); ++t)
    for (int l = 0; l < chain.levels(); ++l) {
      const double g = p.own_generation(t, chain.energy(t, l));
      u.largest = std::max(u.largest, whole_units(g));
      if (u.fractional_t < 0 && std::abs(g - std::round(g)) > StoragePhysics::kTolerance)
        u.fractional_t = t, u.fractional_l = l, u.fractional = g;
    }
  return u;
}

}  // namespace

void require_liftable(const Population& users, const RenewableChain& chain) {
  users.require_linear_utility("lifting the demand-game equilibrium (docs/model.md 3.5)");
  std::vector<GenerationUnits> units;
  for (const StoragePhysics& p : users.physics) units.push_back(generation_units(p, chain));
  for (std::size_t i = 0; i < users.size(); ++i) {
    const GenerationUnits g =
        users.physics_index.empty() ? GenerationUnits{} : units[static_cast<std::size_t>(users.physics_index[i])];
    const StoragePhysics& p = users.storage_physics(i);
    if (g.largest == 0 && std::int64_t{users.cmax[i]} < std::int64_t{users.dmax[i]} + users.bmax[i])
      throw Error(users.user_key(i, "cmax"),
                  fmt::format("user {} has cmax = {} < dmax + bmax = {} + {}; the demand-game equilibrium can be "
                              "lifted to the storage game only if every user can consume d + b (cmax ≥ dmax + bmax)",
                              i + 1, users.cmax[i], users.dmax[i], users.bmax[i]));
    if (g.largest > 0 && std::int64_t{users.cmax[i]} < std::int64_t{users.dmax[i]} + users.bmax[i] + g.largest)
      throw Error(users.user_key(i, "cmax"), fmt::format("user {} has cmax = {} < dmax + bmax + ĝ = {} + {} + {} (ĝ: the most own "
                                       "generation in whole units); the demand-game equilibrium can be lifted to the "
                                       "storage game only if every user can consume d + b + ĝ",
                                       i + 1, users.cmax[i], users.dmax[i], users.bmax[i], g.largest));
    if (users.bmax[i] == 0) continue;
    if (!p.ideal_storage() && users.initial_storage[i] != 0)
      throw Error(users.user_key(i, "initial_storage"),
                  fmt::format("user {} has a battery with losses, rate limits or costs and initial storage b¹ = {}; "
                              "the demand game G2 applies to such a battery only when it starts empty "
                              "(initial_storage = 0, then never storing is optimal with linear utility); solve the "
                              "storage game with smg learn instead",
                              i + 1, users.initial_storage[i]));
    if (g.fractional_t >= 0)
      throw Error(users.user_key(i, p.generation_share ? "generation_share" : "generation"),
                  fmt::format("user {} has a battery and own generation {} at stage {}, level {}, not a whole number "
                              "of units: its fraction would be stored, which the demand game G2 does not model; the "
                              "demand game applies with a battery only to whole-unit own generation (or use bmax = 0, "
                              "or solve the storage game with smg learn)",
                              i + 1, g.fractional, g.fractional_t + 1, chain.level(g.fractional_l)));
  }
}

}  // namespace smg
