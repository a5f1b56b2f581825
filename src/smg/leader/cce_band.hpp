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
#include <cstdint>
#include <optional>
#include <vector>

#include "smg/storage_game/storage_game.hpp"

namespace smg {

struct CceBand {
  double lowest = 0, highest = 0;  ///< min and max of E_μ[U] over the CCEs μ
  /// The joint actions, user-major digits: joint j has user u's local action (j / Π_{v>u} A_v) % A_u.
  std::vector<int> action_counts;
  std::vector<double> lowest_distribution, highest_distribution;  ///< μ attaining each bound
  /// U at a pure Nash equilibrium, found by best-response dynamics from the joint action 0 (each
  /// user in turn to a best response, staying where it plays one already, until none moves; it stops in a potential game);
  /// unset if it had not stopped after 1000 rounds. Which equilibrium depends on the start.
  std::optional<double> pure_nash;
};

/// Throws SettingsError naming "users" when a class has a battery or the joint actions exceed
/// `max_joint_actions`, "leader" when the game has no leader costs; smg::Error if CLP fails.
CceBand stage_cce_band(const StorageGame& game, int t, int l, std::size_t max_joint_actions = 100'000);

/// The largest number of joint actions the CCE band enumerates in one stage game by default.
inline constexpr std::size_t kCceBandMaxJointActions = 100'000;
/// The largest stage game "auto" computes the band of (smg learn's cce_band): about 1.4 s for 9
/// stage games of 15625 joint actions, 26 s at 78125 (bench: docs/model.md 2.6).
inline constexpr std::size_t kCceBandAutoJointActions = 20'000;

/// The band of the whole game without storage (docs/model.md 2.6): over the correlated devices that
/// draw, at every stage game (t, e), a joint action from a CCE μ_{t,e} of that stage game, E[U] =
/// Σ_{t,e} Pr(e^t = e)·E_{μ_{t,e}}[U_t], so its ends are the reach-weighted sums of the stage bands'.
struct GameCceBand {
  struct Stage {
    int t = 0, level = 0;
    double probability = 0;  ///< Pr(e^t = e)
    std::size_t joint_actions = 0;
    double lowest = 0, highest = 0;
    std::optional<double> pure_nash;
  };
  double lowest = 0, highest = 0;
  /// Σ Pr·(stage pure_nash): U of a pure Markov Nash equilibrium, if every stage game has one.
  std::optional<double> pure_nash;
  std::vector<Stage> stages;  ///< the stage games with Pr > 0, s = t·L + l order
  std::size_t max_joint_actions = kCceBandMaxJointActions;  ///< the limit used
  std::size_t largest_joint_actions = 0;                    ///< over the stage games
  double seconds = 0;
  /// Whether `U` lies in [lowest − tolerance, highest + tolerance].
  bool contains(double U, double tolerance = 1e-9) const { return U >= lowest - tolerance && U <= highest + tolerance; }
};

/// The joint actions of the largest stage game with Pr > 0 (as a double: it may exceed any integer).
double largest_stage_joint_actions(const StorageGame& game);

/// Throws as stage_cce_band (SettingsError "users" on a battery or a stage game above the limit).
GameCceBand game_cce_band(const StorageGame& game, std::size_t max_joint_actions = kCceBandMaxJointActions);

}  // namespace smg
