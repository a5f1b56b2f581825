#pragma once
// The CCE band of one stage game (docs/model.md 2.6): the lowest and the highest expected leader
// stage payoff U over all coarse correlated equilibria of the stage game (t, e) of a game without
// storage (every class bmax = 0), each user a player of its own. A CCE is a distribution μ over
// joint actions a (one feasible (d, c) per user) with, for every user u and every action a'_u,
//   Σ_a μ(a)·[u_u(a) − u_u(a'_u, a_−u)] ≥ 0,   u_u(a) = H_u(c_u) − cost − (slope·D + intercept)·d_u,
// a linear program in μ (Σ μ = 1, μ ≥ 0) with objective Σ_a μ(a)·U(a), U from
// stage_leader_payoff at D = Σ d. Solved twice by COIN-OR CLP (dual simplex). The joint actions
// are enumerated: small games only (`max_joint_actions`).

#include <cstddef>
#include <vector>

#include "smg/storage_game/storage_game.hpp"

namespace smg {

struct CceBand {
  double lowest = 0, highest = 0;  ///< min and max of E_μ[U] over the CCEs μ
  /// The joint actions, user-major digits: joint j has user u's local action (j / Π_{v>u} A_v) % A_u.
  std::vector<int> action_counts;
  std::vector<double> lowest_distribution, highest_distribution;  ///< μ attaining each bound
};

/// Throws SettingsError naming "users" when a class has a battery or the joint actions exceed
/// `max_joint_actions`, "leader" when the game has no leader costs; smg::Error if CLP fails.
CceBand stage_cce_band(const StorageGame& game, int t, int l, std::size_t max_joint_actions = 100'000);

}  // namespace smg
