#pragma once
// Backward induction for one user's (one class's: its members are identical) finite-horizon
// MDP (docs/model.md 4.5, source Algorithm 4): states (t, e, b), feasible actions (d, c), reward
// H(c) − (a(e)·(d + m_−i(t, e)) + b(e))·d where m_−i is the believed mean of the others' total
// demand (the price is affine in D_−i, so the mean is a sufficient statistic) minus the
// action's storage cost; e moves by q̂, b' by StorageGame::transition (b + d − c for ideal
// storage, else a lottery between two neighbouring levels). Ties go to the lowest action index
// (by d, then c), so results are reproducible.

#include <cstdint>
#include <vector>

#include "smg/storage_game/storage_game.hpp"

namespace smg {

/// Reusable buffers, one per thread.
struct MdpWorkspace {
  std::vector<double> value_next, value_now, continuation, best_given_available, utility, flow_value;
  std::vector<int> consumption_given_available;
};

/// Solves the MDP of a member of class i against `belief` (T·L entries, s = t·L + l). Writes the optimal local
/// action of every state (t, l, b) to `actions` (T·L·(bmax+1) entries, in state order, i.e.
/// from PurePolicy::action at game.state_index(i, 0, 0, 0)) and returns the optimal
/// expected value from p¹ and the initial storage level. If `value_function` is not null, writes
/// the optimal value V(t, l, b) of every state to it (the same layout as `actions`).
double mdp_best_response(const StorageGame& game, std::size_t i, const double* belief, std::int32_t* actions,
                         MdpWorkspace& work, double* value_function = nullptr);

/// Prepares `work` for mdp_stage on class i (its utility values and buffers).
void mdp_prepare_stage(const StorageGame& game, std::size_t i, MdpWorkspace& work);
/// One step of backward induction at stage game (t, l) of class i against the others' mean
/// demand m: given continuation[b'] (storage_levels(i) entries, the value of reaching b'
/// after the stage), writes value[b] = max over the feasible actions k at b of
/// H(c) − cost − (a·(d + m) + b)·d + E[continuation(b')] and its action (ties: lowest k).
/// `work` must have been prepared for class i (mdp_prepare_stage).
void mdp_stage(const StorageGame& game, std::size_t i, int t, int l, double m, const double* continuation,
               double* value, std::int32_t* actions, MdpWorkspace& work);

/// The same MDP evaluated under class i's mixed policy `policy` (its class_probabilities(i)
/// action probabilities, from Policy::probability at game.probability_index(i, 0, 0, 0)):
/// writes Q^π(t, l, b, k), the expected reward of action k at (t, l, b) followed by π, to `q`
/// (the same layout as `policy`) and returns π's expected value from p¹ and the initial level.
double mdp_policy_q_values(const StorageGame& game, std::size_t i, const double* belief, const double* policy,
                           double* q, MdpWorkspace& work);

/// Best responses of every class (parallel over classes; `beliefs` is classes·T·L, class-major).
/// Returns the optimal values; fills `policy`.
std::vector<double> mdp_best_responses(const StorageGame& game, const std::vector<double>& beliefs, PurePolicy& policy);
/// The same for the classes [first, last) only (a process's shard, class_shards.hpp): their
/// values and actions; the other classes' entries are 0 and left as they were.
std::vector<double> mdp_best_responses(const StorageGame& game, const std::vector<double>& beliefs, PurePolicy& policy,
                                       std::size_t first, std::size_t last);

}  // namespace smg
