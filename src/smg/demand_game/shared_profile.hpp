#pragma once
// A G2 solution's per-user profile shared out across processes (DemandGameSolution::parts,
// docs/parallel.md): each process holds the demands and values of its part of the users, and
// these collectives bring them to rank 0, the process that writes the outputs, in user
// order: whole (gather_profiles, for outputs that read users one by one: demands.csv, the JSON
// per user) or streamed in chunks of a few MB (for demands.npy and values.npy, so that no
// process ever holds every user's demands). Every process of the group calls each of them,
// in the same order; on a solution that is not shared they read the process's own arrays.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <utility>

#include "smg/demand_game/demand_game_solution.hpp"

namespace smg {

/// Collective: rank 0's solution receives every user's demands and values (then no longer
/// shared); the other processes' keep none. Nothing happens to a solution that is not shared.
void gather_profiles(DemandGameSolution& solution);

/// Collective: the least and largest demand over every user and stage game.
std::pair<std::int32_t, std::int32_t> demand_range(const DemandGameSolution& solution);

/// Collective: on rank 0, calls write(chunk) with every demand as stored (bytes_per_demand()
/// bytes each), stage-major s·n + i, in order, in consecutive chunks; elsewhere never.
void stream_demands(const DemandGameSolution& solution, const std::function<void(std::span<const std::byte>)>& write);

/// Collective: the same for the values V̂_i (doubles), in user order.
void stream_values(const DemandGameSolution& solution, const std::function<void(std::span<const double>)>& write);

}  // namespace smg
