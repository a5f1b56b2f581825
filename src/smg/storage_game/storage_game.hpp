#pragma once
// The full storage game G1 (docs/model.md 2.4–2.5) laid out flat for its solvers, on classes of
// identical users. Users with identical parameters (θ or utility table, D, B, C, initial
// storage) form a class: index i of StorageGame and of every G1 algorithm is a class with
// count(i) ≥ 1 members, who start identical, get identical beliefs and take identical
// (deterministically tie-broken) best responses, so one policy, one belief and one MDP per
// class suffice; totals over users weight each class by its count. A member's "others" are
// the count(i) − 1 other members of its class plus every member of the other classes.
// Per class: the feasible actions (d, c) at each storage level b (b + d − bmax ≤ c ≤ b + d,
// c ∈ C, d ∈ D), the utility table H(0..cmax); per stage game (t, l) the price coefficients
// a(e), b(e) (for all n users). States of class i are (t, l, b); policies index them
// through this layout.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "smg/demand_game/demand_profile.hpp"
#include "smg/demand_game/lifting.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// Per-class loops run in parallel (OpenMP) from this many classes on; below it the threads
/// would cost more than they save.
inline constexpr std::int64_t kParallelUsers = 64;

/// How the users of a population are grouped into the classes of a StorageGame.
enum class UserClasses {
  Identical,  ///< users with identical parameters form one class (default)
  PerUser,    ///< every user is a class of its own: the per-user game (tests, comparisons)
};

class StorageGame {
 public:
  /// Copies what it needs from `scenario` (validated). Classes are numbered in the order of
  /// their first member in the population. Classes with the same (dmin, dmax, bmax, cmax)
  /// share one action table. Throws smg::Error if a storage level of some class has no
  /// feasible action, or if the game's policy would not fit in memory.
  explicit StorageGame(const Scenario& scenario, UserClasses grouping = UserClasses::Identical);

  /// Number of classes.
  std::size_t classes() const { return count_.size(); }
  /// Number of users, Σ_i count(i).
  std::size_t users() const { return users_; }
  /// Members of class i (≥ 1).
  std::int64_t count(std::size_t i) const { return count_[i]; }
  /// count(i) as a weight.
  double weight(std::size_t i) const { return static_cast<double>(count_[i]); }
  /// Index (0-based, in the population) of the first member of class i.
  std::size_t first_user(std::size_t i) const { return first_user_[i]; }
  /// The class of every user of the population the game was built from (users() entries).
  std::vector<std::uint32_t> user_classes() const;

  int stages() const { return T_; }
  int levels() const { return L_; }
  const RenewableChain& chain() const { return chain_; }
  const std::optional<LeaderCosts>& leader() const { return leader_; }
  /// Stage game s = t·L + l: price P = a·D + b, energy e.
  double slope(int t, int l) const { return a_[static_cast<std::size_t>(t * L_ + l)]; }
  double intercept(int t, int l) const { return b_[static_cast<std::size_t>(t * L_ + l)]; }
  double energy(int t, int l) const { return chain_.energy(t, l); }

  /// Storage levels of class i: 0..bmax_i, so bmax_i + 1 of them.
  int storage_levels(std::size_t i) const { return kind(i).bmax + 1; }
  int initial_storage(std::size_t i) const { return initial_[i]; }
  std::int32_t dmin(std::size_t i) const { return kind(i).dmin; }
  std::int32_t dmax(std::size_t i) const { return kind(i).dmax; }
  std::int32_t cmax(std::size_t i) const { return kind(i).cmax; }
  std::int32_t bmax(std::size_t i) const { return kind(i).bmax; }
  /// Feasible actions of class i at level b: local indices k = 0..action_count(i, b)−1,
  /// ordered by d, then c.
  int action_count(std::size_t i, int b) const {
    return static_cast<int>(kind(i).offset[static_cast<std::size_t>(b) + 1] -
                            kind(i).offset[static_cast<std::size_t>(b)]);
  }
  StorageAction action(std::size_t i, int b, int k) const {
    const Kind& u = kind(i);
    const std::size_t j = u.offset[static_cast<std::size_t>(b)] + static_cast<std::size_t>(k);
    return {u.demand[j], u.consumption[j]};
  }
  /// The demands and consumptions of the actions at level b of class i (action_count entries).
  const std::int32_t* demands(std::size_t i, int b) const {
    return kind(i).demand.data() + kind(i).offset[static_cast<std::size_t>(b)];
  }
  const std::int32_t* consumptions(std::size_t i, int b) const {
    return kind(i).consumption.data() + kind(i).offset[static_cast<std::size_t>(b)];
  }
  /// Actions of class i summed over its storage levels (one stage game's worth).
  std::size_t actions_per_stage(std::size_t i) const { return kind(i).offset.back(); }
  /// H_i(c), c ∈ 0..cmax_i.
  double utility(std::size_t i, std::int32_t c) const {
    return table_[i] < 0 ? theta_[i] * c : tables_[static_cast<std::size_t>(table_[i])][static_cast<std::size_t>(c)];
  }
  /// θ_i of a class with linear utility (0 for a utility table), and its table (−1 if linear).
  double theta(std::size_t i) const { return theta_[i]; }
  bool linear_utility(std::size_t i) const { return table_[i] < 0; }
  /// Writes H_i(0..cmax_i) to `out` (cmax_i + 1 entries).
  void utility_table(std::size_t i, double* out) const {
    for (std::int32_t c = 0; c <= cmax(i); ++c) out[c] = utility(i, c);
  }

  /// Index of state (t, l, b) of class i among all classes' states (pure policies).
  std::size_t state_index(std::size_t i, int t, int l, int b) const {
    return state_base_[i] + static_cast<std::size_t>(t * L_ + l) * static_cast<std::size_t>(storage_levels(i)) +
           static_cast<std::size_t>(b);
  }
  std::size_t states() const { return state_base_.back(); }
  /// Index of the first action probability of state (t, l, b) of class i (mixed policies).
  std::size_t probability_index(std::size_t i, int t, int l, int b) const {
    return probability_base_[i] + static_cast<std::size_t>(t * L_ + l) * actions_per_stage(i) +
           kind(i).offset[static_cast<std::size_t>(b)];
  }
  std::size_t probabilities() const { return probability_base_.back(); }
  /// Index of level b of class i in a flat per-class distribution over storage levels.
  std::size_t level_index(std::size_t i, int b) const { return level_base_[i] + static_cast<std::size_t>(b); }
  std::size_t level_entries() const { return level_base_.back(); }
  /// Number of nodes of the tree of renewable-path prefixes with positive probability
  /// (Σ_t of the reachable paths of length t), saturated at `cap`.
  std::uint64_t tree_nodes(std::uint64_t cap) const;

 private:
  /// The action table shared by classes with the same bounds.
  struct Kind {
    std::int32_t dmin = 0, dmax = 0, bmax = 0, cmax = 0;
    std::vector<std::size_t> offset;  ///< start of level b's actions; bmax + 2 entries
    std::vector<std::int32_t> demand, consumption;
  };
  const Kind& kind(std::size_t i) const { return kinds_[static_cast<std::size_t>(kind_[i])]; }

  std::size_t users_ = 0;
  int T_ = 0, L_ = 0;
  RenewableChain chain_;
  std::vector<double> a_, b_;
  std::vector<Kind> kinds_;
  // Per class.
  std::vector<std::int64_t> count_;
  std::vector<std::size_t> first_user_;
  std::vector<std::int32_t> kind_, initial_;
  std::vector<double> theta_;
  std::vector<std::int32_t> table_;  // index into tables_, −1 for linear θ·c
  std::vector<std::vector<double>> tables_;
  std::vector<std::size_t> state_base_, probability_base_, level_base_;  // classes + 1 entries each
  // Runs of consecutive users of one class: run r starts at user run_begin_[r].
  std::vector<std::size_t> run_begin_;
  std::vector<std::uint32_t> run_class_;
  std::optional<LeaderCosts> leader_;
};

/// A pure private Markovian strategy profile: per state (StorageGame::state_index) the
/// local index of the chosen action (the same for every member of a class).
struct PurePolicy {
  std::vector<std::int32_t> action;
};

/// A mixed private Markovian strategy profile: per state (StorageGame::probability_index)
/// a distribution over the feasible actions, stored flat (one per class).
struct Policy {
  std::vector<double> probability;

  /// Every feasible action equally likely at every state (docs/model.md 4.6 start).
  static Policy uniform(const StorageGame& game);
  /// One-hot distributions of a pure profile.
  static Policy from_pure(const StorageGame& game, const PurePolicy& pure);
};

/// Throws smg::Error if a mixed policy of `game` would not fit in memory (checked before
/// every allocation of one).
void require_policy_memory(const StorageGame& game);

/// The lifted G2 equilibrium (docs/model.md 3.5): a(t, e, b) = (d*(t, e), d*(t, e) + b) per class.
/// `demands` is over users, as DemandGameSolution::demands. Throws smg::Error unless every
/// user can consume d + b (require_liftable) and every class's members have the same demands
/// (else build the game with UserClasses::PerUser).
PurePolicy lifted_policy(const StorageGame& game, const Population& users, const DemandProfile& demands);

/// Local index of action (d, c) at level b of class i, or −1 if it is not feasible.
int find_action(const StorageGame& game, std::size_t i, int b, std::int32_t d, std::int32_t c);

}  // namespace smg
