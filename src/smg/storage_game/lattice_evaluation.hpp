#pragma once
// The (t, e) lattice (docs/model.md 4.6): each user's own process (e^t, b_i^t) is a Markov chain,
// the same for every member of a class (index i below is a class),
// so its joint distribution over (t, l, b) is exact by forward propagation. The coupling
// through the price needs E[d_i·D_−i]; it equals Σ_{t,l} Pr(t,l)·E[d_i|t,l]·E[D_−i|t,l]
// exactly when every other user's demand distribution at (t, l) does not depend on its
// storage level (the lattice is then exact); otherwise this is the Markov (mean-field)
// model of docs/model.md 4.5 with m_−i(t, e) = E[D_−i^t | e^t = e].

#include <vector>

#include "smg/storage_game/evaluation.hpp"

namespace smg {

struct LatticePass {
  int stage_games = 0;                  ///< S = T·L
  std::vector<double> reach;            ///< Pr(e^t = e_l), s = t·L + l
  std::vector<double> own_demand;       ///< a member's E[d_i; e^t = e_l] (not divided by Pr), i·S + s
  std::vector<double> own_value;        ///< a member's E[Σ_t H_i(c) − a·d_i² − b·d_i], per class
  std::vector<double> own_payment;      ///< a member's E[Σ_t a·d_i² + b·d_i], per class
  std::vector<double> total_demand;     ///< E[D^t | e^t = e_l] over all users, per s (0 where Pr = 0)
  std::vector<double> demand_variance;  ///< Σ_j Var(d_j | e^t = e_l) over all users, per s

  /// m_−i(t, e) = E[D_−i^t | e^t = e] of a member of class i (0 where Pr = 0).
  double others_mean(std::size_t i, int s) const {
    const double p = reach[static_cast<std::size_t>(s)];
    return p > 0 ? total_demand[static_cast<std::size_t>(s)] -
                       own_demand[i * static_cast<std::size_t>(stage_games) + static_cast<std::size_t>(s)] / p
                 : 0.0;
  }
  /// V_i in the lattice model: own_value − Σ_s a_s·E[d_i; s]·m_−i(s).
  double value(const StorageGame& game, std::size_t i) const;
  /// A member's bill E[Σ_t P^t·d_i^t] in the lattice model: own_payment + Σ_s a_s·E[d_i; s]·m_−i(s).
  double bill(const StorageGame& game, std::size_t i) const;
};

/// Pr(e^t = e_l, b_i^t = b) of a member of class i under `policy`, flat over (t·L + l)·(bmax+1) + b.
std::vector<double> storage_distribution(const StorageGame& game, const Policy& policy, std::size_t i);
/// The same from class i's action probabilities alone: `probabilities` points at its entry
/// probability_index(i, 0, 0, 0) (class_probabilities(i) numbers), wherever they are held
/// (policy_blocks.hpp).
std::vector<double> storage_distribution(const StorageGame& game, const double* probabilities, std::size_t i);

/// One forward pass per class (parallel over classes, results independent of thread count).
/// On a window of the game (StorageGame::window, one per process, the windows tiling the game
/// in rank order) a collective: the per-class parts are the window's, the totals over every
/// class, with the bits of the whole game's pass.
LatticePass lattice_pass(const StorageGame& game, const Policy& policy);

/// Values, leader payoff and stage expectations from the lattice. Exact only when
/// demands_depend_only_on_stage(game, policy); `exact` in the result says so. On a window (as
/// lattice_pass) the values and bills are the window's classes'.
ProfileEvaluation evaluate_lattice(const StorageGame& game, const Policy& policy);

}  // namespace smg
