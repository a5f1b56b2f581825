#pragma once
// What each kind of household pays: a user's expected bill E[Σ_t P^t·d_i^t] (docs/model.md 2.3:
// the aggregator's revenue is the sum of the bills), summed over each [[users]] group of the
// scenario (Population::group_first) and per user of the group,
//   under a demand-game solution   Σ_{t,e} Pr(t, e)·P(t, e)·Σ_{i ∈ group} d_i*(t, e),
//   under a flat tariff p̄          T·p̄·Σ_{i ∈ group} d_i (every stage the same demand and price).
// Against the flat tariff, a group whose bill rises loses by the tariff, one whose bill falls wins.

#include <cstdint>
#include <string>
#include <vector>

#include "smg/demand_game/demand_game_solution.hpp"
#include "smg/leader/flat_tariff.hpp"
#include "smg/model/population.hpp"

namespace smg {

struct GroupBill {
  std::string group;  ///< "users[0]", …; "users" for users built without groups
  std::int64_t users = 0;
  double total = 0;  ///< Σ over the group's users of E[Σ_t P^t·d_i^t], money

  double per_user() const { return users > 0 ? total / static_cast<double>(users) : 0; }
};

/// The bills of `solution`'s equilibrium, one per group of `users` (the scenario it solved).
/// Empty when the solution has no profiles (totals only).
std::vector<GroupBill> group_bills(const Population& users, const DemandGameSolution& solution);

/// The bills of an evaluated storage-game policy (issue 21 §3 on G1): a member of class c pays
/// class_bills[c] (ProfileEvaluation::bills, E[Σ_t P^t·d^t]), `class_of` gives each user's class
/// (StorageGame::user_classes). Empty when `class_bills` is.
std::vector<GroupBill> group_bills(const Population& users, const std::vector<std::uint32_t>& class_of,
                                   const std::vector<double>& class_bills);

/// The bills under the flat tariff `flat` over `stages` stages.
std::vector<GroupBill> group_bills(const Population& users, const FlatTariffResponse& flat, int stages);

}  // namespace smg
