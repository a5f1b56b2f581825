#pragma once
// The full storage game G1 (SPEC 2.4–2.5) laid out flat for its solvers: per user the
// feasible actions (d, c) at each storage level b (b + d − bmax ≤ c ≤ b + d, c ∈ C_i,
// d ∈ D_i), the utility table H_i(0..cmax), and the price coefficients a(e), b(e) of every
// stage game (t, l). States of user i are (t, l, b); policies index them through this layout.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <optional>

#include "smg/demand_game/lifting.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// Per-user loops run in parallel (OpenMP) from this many users on; below it the threads
/// would cost more than they save.
inline constexpr std::int64_t kParallelUsers = 64;

class StorageGame {
 public:
  /// Copies what it needs from `scenario` (validated). Throws smg::Error if a storage level
  /// of some user has no feasible action.
  explicit StorageGame(const Scenario& scenario);

  std::size_t users() const { return n_; }
  int stages() const { return T_; }
  int levels() const { return L_; }
  const RenewableChain& chain() const { return chain_; }
  const std::optional<LeaderCosts>& leader() const { return leader_; }
  /// Stage game s = t·L + l: price P = a·D + b, energy e.
  double slope(int t, int l) const { return a_[static_cast<std::size_t>(t * L_ + l)]; }
  double intercept(int t, int l) const { return b_[static_cast<std::size_t>(t * L_ + l)]; }
  double energy(int t, int l) const { return chain_.energy(t, l); }

  /// Storage levels of user i: 0..bmax_i, so bmax_i + 1 of them.
  int storage_levels(std::size_t i) const { return bmax_[i] + 1; }
  int initial_storage(std::size_t i) const { return initial_[i]; }
  std::int32_t dmin(std::size_t i) const { return dmin_[i]; }
  std::int32_t dmax(std::size_t i) const { return dmax_[i]; }
  /// Feasible actions of user i at level b: local indices k = 0..action_count(i, b)−1,
  /// ordered by d, then c.
  int action_count(std::size_t i, int b) const { return action_begin(i, b + 1) - action_begin(i, b); }
  StorageAction action(std::size_t i, int b, int k) const {
    const std::size_t j = action_base_[i] + static_cast<std::size_t>(action_begin(i, b) + k);
    return {demand_[j], consumption_[j]};
  }
  /// The demands and consumptions of the actions at level b of user i (action_count entries).
  const std::int32_t* demands(std::size_t i, int b) const { return demand_.data() + action_base_[i] + static_cast<std::size_t>(action_begin(i, b)); }
  const std::int32_t* consumptions(std::size_t i, int b) const {
    return consumption_.data() + action_base_[i] + static_cast<std::size_t>(action_begin(i, b));
  }
  /// cmax_i + 1.
  int utility_levels(std::size_t i) const { return static_cast<int>(utility_base_[i + 1] - utility_base_[i]); }
  /// H_i(0..cmax_i).
  const double* utilities(std::size_t i) const { return utility_.data() + utility_base_[i]; }
  /// Actions of user i summed over its storage levels (one stage game's worth).
  int actions_per_stage(std::size_t i) const { return action_begin(i, bmax_[i] + 1); }
  /// H_i(c).
  double utility(std::size_t i, std::int32_t c) const { return utility_[utility_base_[i] + static_cast<std::size_t>(c)]; }

  /// Index of state (t, l, b) of user i among all users' states (pure policies).
  std::size_t state_index(std::size_t i, int t, int l, int b) const {
    return state_base_[i] + static_cast<std::size_t>((t * L_ + l) * storage_levels(i) + b);
  }
  std::size_t states() const { return state_base_[n_]; }
  /// Index of the first action probability of state (t, l, b) of user i (mixed policies).
  std::size_t probability_index(std::size_t i, int t, int l, int b) const {
    return probability_base_[i] + static_cast<std::size_t>((t * L_ + l) * actions_per_stage(i) + action_begin(i, b));
  }
  std::size_t probabilities() const { return probability_base_[n_]; }
  /// Index of level b of user i in a flat per-user distribution over storage levels.
  std::size_t level_index(std::size_t i, int b) const { return level_base_[i] + static_cast<std::size_t>(b); }
  std::size_t level_entries() const { return level_base_[n_]; }
  /// Number of nodes of the tree of renewable-path prefixes with positive probability
  /// (Σ_t of the reachable paths of length t), saturated at `cap`.
  std::uint64_t tree_nodes(std::uint64_t cap) const;

 private:
  int action_begin(std::size_t i, int b) const { return action_offset_[offset_base_[i] + static_cast<std::size_t>(b)]; }

  std::size_t n_ = 0;
  int T_ = 0, L_ = 0;
  RenewableChain chain_;
  std::vector<double> a_, b_;
  std::vector<std::int32_t> dmin_, dmax_, bmax_, initial_;
  std::vector<std::size_t> offset_base_;   // user → into action_offset_ (bmax + 2 entries)
  std::vector<int> action_offset_;         // start of level b's actions in the user's list
  std::vector<std::size_t> action_base_;   // user → into demand_/consumption_
  std::vector<std::int32_t> demand_, consumption_;
  std::vector<std::size_t> utility_base_;  // user → into utility_ (cmax + 1 entries)
  std::vector<double> utility_;
  std::vector<std::size_t> state_base_, probability_base_, level_base_;  // n + 1 entries each
  std::optional<LeaderCosts> leader_;
};

/// A pure private Markovian strategy profile: per state (StorageGame::state_index) the
/// local index of the chosen action.
struct PurePolicy {
  std::vector<std::int32_t> action;
};

/// A mixed private Markovian strategy profile: per state (StorageGame::probability_index)
/// a distribution over the feasible actions, stored flat.
struct Policy {
  std::vector<double> probability;

  /// Every feasible action equally likely at every state (SPEC 4.6 start).
  static Policy uniform(const StorageGame& game);
  /// One-hot distributions of a pure profile.
  static Policy from_pure(const StorageGame& game, const PurePolicy& pure);
};

/// The lifted G2 equilibrium (SPEC 3.5): a_i(t, e, b) = (d*_i(t, e), d*_i(t, e) + b).
/// `demands` is stage-major (s·n + i), as DemandGameSolution::demands. Throws smg::Error
/// unless every user can consume d + b (require_liftable).
PurePolicy lifted_policy(const StorageGame& game, const Population& users, const std::vector<std::int32_t>& demands);

/// Local index of action (d, c) at level b of user i, or −1 if it is not feasible.
int find_action(const StorageGame& game, std::size_t i, int b, std::int32_t d, std::int32_t c);

}  // namespace smg
