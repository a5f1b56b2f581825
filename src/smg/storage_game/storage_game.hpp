#pragma once
// The full storage game G1 (SPEC 2.4–2.5) laid out flat for its solvers: per user the
// feasible actions (d, c) at each storage level b (b + d − bmax ≤ c ≤ b + d, c ∈ C_i,
// d ∈ D_i), the utility table H_i(0..cmax), and the price coefficients a(e), b(e) of every
// stage game (t, l). States of user i are (t, l, b); policies index them through this layout.

#include <cstddef>
#include <cstdint>
#include <vector>

#include <optional>

#include "smg/demand_game/demand_profile.hpp"
#include "smg/demand_game/lifting.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// Per-user loops run in parallel (OpenMP) from this many users on; below it the threads
/// would cost more than they save.
inline constexpr std::int64_t kParallelUsers = 64;

class StorageGame {
 public:
  /// Copies what it needs from `scenario` (validated). Users with the same (dmin, dmax,
  /// bmax, cmax) share one action table, so memory per user is a few dozen bytes.
  /// Throws smg::Error if a storage level of some user has no feasible action.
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
  int storage_levels(std::size_t i) const { return kind(i).bmax + 1; }
  int initial_storage(std::size_t i) const { return initial_[i]; }
  std::int32_t dmin(std::size_t i) const { return kind(i).dmin; }
  std::int32_t dmax(std::size_t i) const { return kind(i).dmax; }
  std::int32_t cmax(std::size_t i) const { return kind(i).cmax; }
  /// Feasible actions of user i at level b: local indices k = 0..action_count(i, b)−1,
  /// ordered by d, then c.
  int action_count(std::size_t i, int b) const { return kind(i).offset[b + 1] - kind(i).offset[b]; }
  StorageAction action(std::size_t i, int b, int k) const {
    const Kind& u = kind(i);
    const std::size_t j = static_cast<std::size_t>(u.offset[b] + k);
    return {u.demand[j], u.consumption[j]};
  }
  /// The demands and consumptions of the actions at level b of user i (action_count entries).
  const std::int32_t* demands(std::size_t i, int b) const { return kind(i).demand.data() + kind(i).offset[b]; }
  const std::int32_t* consumptions(std::size_t i, int b) const {
    return kind(i).consumption.data() + kind(i).offset[b];
  }
  /// Actions of user i summed over its storage levels (one stage game's worth).
  int actions_per_stage(std::size_t i) const { return kind(i).offset.back(); }
  /// H_i(c), c ∈ 0..cmax_i.
  double utility(std::size_t i, std::int32_t c) const {
    return table_[i] < 0 ? theta_[i] * c : tables_[static_cast<std::size_t>(table_[i])][static_cast<std::size_t>(c)];
  }
  /// Writes H_i(0..cmax_i) to `out` (cmax_i + 1 entries).
  void utility_table(std::size_t i, double* out) const {
    for (std::int32_t c = 0; c <= cmax(i); ++c) out[c] = utility(i, c);
  }

  /// Index of state (t, l, b) of user i among all users' states (pure policies).
  std::size_t state_index(std::size_t i, int t, int l, int b) const {
    return state_base_[i] + static_cast<std::size_t>((t * L_ + l) * storage_levels(i) + b);
  }
  std::size_t states() const { return state_base_[n_]; }
  /// Index of the first action probability of state (t, l, b) of user i (mixed policies).
  std::size_t probability_index(std::size_t i, int t, int l, int b) const {
    return probability_base_[i] + static_cast<std::size_t>((t * L_ + l) * actions_per_stage(i) + kind(i).offset[b]);
  }
  std::size_t probabilities() const { return probability_base_[n_]; }
  /// Index of level b of user i in a flat per-user distribution over storage levels.
  std::size_t level_index(std::size_t i, int b) const { return level_base_[i] + static_cast<std::size_t>(b); }
  std::size_t level_entries() const { return level_base_[n_]; }
  /// Number of nodes of the tree of renewable-path prefixes with positive probability
  /// (Σ_t of the reachable paths of length t), saturated at `cap`.
  std::uint64_t tree_nodes(std::uint64_t cap) const;

 private:
  /// The action table shared by users with the same bounds.
  struct Kind {
    std::int32_t dmin = 0, dmax = 0, bmax = 0, cmax = 0;
    std::vector<int> offset;  ///< start of level b's actions; bmax + 2 entries
    std::vector<std::int32_t> demand, consumption;
  };
  const Kind& kind(std::size_t i) const { return kinds_[static_cast<std::size_t>(kind_[i])]; }

  std::size_t n_ = 0;
  int T_ = 0, L_ = 0;
  RenewableChain chain_;
  std::vector<double> a_, b_;
  std::vector<Kind> kinds_;
  std::vector<std::int32_t> kind_, initial_;
  std::vector<double> theta_;
  std::vector<std::int32_t> table_;  // index into tables_, −1 for linear θ·c
  std::vector<std::vector<double>> tables_;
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
PurePolicy lifted_policy(const StorageGame& game, const Population& users, const DemandProfile& demands);

/// Local index of action (d, c) at level b of user i, or −1 if it is not feasible.
int find_action(const StorageGame& game, std::size_t i, int b, std::int32_t d, std::int32_t c);

}  // namespace smg
