#pragma once
// Lifting a G2 equilibrium to the full storage game G1 (docs/model.md 3.5): with linear utility
// consuming everything available dominates, so a_i(t, e, b) = (d*_i(t, e), d*_i(t, e) + b)
// is a pure private Markovian equilibrium of G1. It needs c = d + b to be feasible for
// every d ∈ D_i and b ∈ B_i: cmax_i ≥ dmax_i + bmax_i.

#include <cstdint>

#include "smg/model/population.hpp"

namespace smg {

struct StorageAction {
  std::int32_t demand = 0;       ///< d
  std::int32_t consumption = 0;  ///< c
};

/// Whether any user has storage (bmax > 0).
bool has_storage(const Population& users);

/// Throws smg::Error naming the first user with cmax < dmax + bmax.
void require_liftable(const Population& users);

/// Throws smg::Error unless the demand game G2 applies to these users: linear utility
/// (docs/model.md 3) and, with storage, a liftable population (docs/model.md 3.5).
void require_demand_game(const Population& users);

/// The lifted action at storage level b for the G2 demand d*.
inline StorageAction lifted_action(std::int32_t d_star, std::int32_t b) { return {d_star, d_star + b}; }

}  // namespace smg
