#pragma once
// Lifting a G2 equilibrium to the full storage game G1 (docs/model.md 3.5): with linear utility
// consuming everything available dominates, so a_i(t, e, b) = (d*_i(t, e), d*_i(t, e) + b)
// is a pure private Markovian equilibrium of G1. It needs c = d + b to be feasible for
// every d ∈ D_i and b ∈ B_i: cmax_i ≥ dmax_i + bmax_i.
//
// With battery physics and own generation (docs/storage-game.md, "Where the demand game G2
// still applies") the lifted action is (d*, d* + ĝ + y(b)): own generation in whole units ĝ
// consumed at once and the whole units y(b) the battery can deliver at b. It is an
// equilibrium when consumption never binds (cmax ≥ dmax + bmax + max ĝ), users whose battery
// has losses, limits or costs start empty, and users with a battery own whole-unit
// generation; require_liftable checks exactly that.

#include <cstdint>

#include "smg/model/population.hpp"
#include "smg/model/scenario.hpp"
#include "smg/renewables/renewable_chain.hpp"

namespace smg {

struct StorageAction {
  std::int32_t demand = 0;       ///< d
  std::int32_t consumption = 0;  ///< c
};

/// Whether any user has storage (bmax > 0).
bool has_storage(const Population& users);

/// Throws smg::Error unless the G2 equilibrium lifts to G1 for these users (see above),
/// naming the first user that breaks a condition and the condition.
void require_liftable(const Population& users, const RenewableChain& chain);

/// Throws smg::Error unless the demand game G2 applies to these users: linear utility
/// (docs/model.md 3) and, with storage or own generation, a liftable population.
void require_demand_game(const Population& users, const RenewableChain& chain);

/// require_demand_game(users, chain) of a scenario, its message prefixed with the place of the
/// [[users]] group in the scenario's file ("a.toml:14: users[1].cmax: …", rethrow_at_scenario_place).
void require_demand_game(const Scenario& scenario);

/// Own generation consumed at once in the lifted action: whole units ⌊g⌋ (within 1e-9).
std::int32_t whole_units(double g);
/// The whole units the battery can deliver from level b in one stage: ⌊min(η_d·(1−λ)·b, ȳ)⌋
/// (b for ideal storage).
std::int32_t deliverable_units(const StoragePhysics& physics, std::int32_t b);

/// The lifted action for the G2 demand d*, `storage` whole units from the battery and
/// `generation` whole units of own generation.
inline StorageAction lifted_action(std::int32_t d_star, std::int32_t storage, std::int32_t generation = 0) {
  return {d_star, d_star + storage + generation};
}

}  // namespace smg
