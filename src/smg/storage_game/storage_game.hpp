#pragma once
// The full storage game G1 (docs/model.md 2.4–2.5) laid out flat for its solvers, on classes of
// identical users. Users with identical parameters (θ or utility table, D, B, C, initial
// storage) form a class: index i of StorageGame and of every G1 algorithm is a class with
// count(i) ≥ 1 members, who start identical, get identical beliefs and take identical
// (deterministically tie-broken) best responses, so one policy, one belief and one MDP per
// class suffice; totals over users weight each class by its count. A member's "others" are
// the count(i) − 1 other members of its class plus every member of the other classes.
// Per class: the feasible actions (d, c) at each storage level b and stage game (t, l), with
// what each does to the battery (the next level as a lottery, the throughput and holding
// cost; ideal storage: b + d − bmax ≤ c ≤ b + d and b' = b + d − c), the utility table
// H(0..cmax); per stage game (t, l) the price coefficients a(e), b(e) (for all n users).
// States of class i are (t, l, b); policies index them through this layout. Solvers read
// storage only through transition / action_cost (docs/storage-game.md).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "smg/demand_game/demand_profile.hpp"
#include "smg/demand_game/lifting.hpp"
#include "smg/model/scenario.hpp"
#include "smg/util/error.hpp"

namespace smg {

/// Per-class loops run in parallel (OpenMP) from this many classes on; below it the threads
/// would cost more than they save, unless the classes are large (threads_over_classes).
inline constexpr std::int64_t kParallelUsers = 64;
/// ... or from two classes on when the classes' (state, action) pairs number at least this:
/// a pass over them then takes some 100 µs, against a few µs for a parallel region.
inline constexpr std::size_t kParallelPairs = std::size_t{1} << 15;

/// How the users of a population are grouped into the classes of a StorageGame.
enum class UserClasses {
  Identical,  ///< users with identical parameters form one class (default)
  PerUser,    ///< every user is a class of its own: the per-user game (tests, comparisons)
};

class StorageGame {
 public:
  /// Copies what it needs from `scenario` (validated). Classes are numbered in the order of
  /// their first member in the population. Classes with the same bounds (dmin, dmax, bmax,
  /// cmax) and physics share one kind; a kind has one action table per distinct own generation
  /// value (one in all when there is none). Throws smg::Error if a storage level of some class has no
  /// feasible action, or if the game's policy would not fit in memory; with a scenario read from
  /// a file, its message begins with the place: "a.toml:15: users[1]: …" (rethrow_at_scenario_place).
  /// Throws smg::Error naming pricing.rule if the price rule is not affine in demand (two-tier):
  /// the beliefs are expected demands, which fix the expected price only when P is affine.
  static void require_price_rule(const PricingRule& pricing);
  explicit StorageGame(const Scenario& scenario, UserClasses grouping = UserClasses::Identical);

  /// The game of classes [first, last) of this one (a process's shard, class_shards.hpp): the
  /// same chain, stages, prices and kinds; its class j is class first + j here, with that class's
  /// count, first user and stream key, and its policies are the slice [probability_index(first,
  /// 0, 0, 0), probability_index(last, 0, 0, 0)) of this game's. users() are the window's members;
  /// class_offset(), whole_classes() and whole_users() say where it was cut from. user_classes()
  /// is not defined on a window (SMG_CHECK). A window of a window is cut from the whole game.
  StorageGame window(std::size_t first, std::size_t last) const;
  /// The window's first class in the whole game (0 for a whole game).
  std::size_t class_offset() const { return class_offset_; }
  /// Classes and users of the whole game this one was cut from (classes(), users() when whole).
  std::size_t whole_classes() const { return whole_classes_ == 0 ? classes() : whole_classes_; }
  std::size_t whole_users() const { return whole_users_ == 0 ? users_ : whole_users_; }
  /// True when this game was cut by window(), even of every class: one process's part of a run of
  /// several, whose sums over classes are collectives. A process holding every class while the
  /// others hold none (fewer classes than processes) must take part in them as the others do.
  bool is_window() const { return window_; }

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
  /// An identity of class i made of its parameters (θ or utility values, D, B, C, initial
  /// storage, physics) and its rank among the classes with the same ones (by first member; 0
  /// unless the game is per user): the same however the population is ordered, so a solver keys
  /// class i's random streams by it and reordering the classes changes no draw.
  std::uint64_t stream_key(std::size_t i) const { return stream_key_[i]; }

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
  /// The largest consumption c of any feasible action of class i (≤ cmax_i; min(cmax_i,
  /// bmax_i + dmax_i) for ideal storage): H_i is never needed beyond it.
  std::int32_t max_consumption(std::size_t i) const { return kind(i).max_consumption; }
  /// Battery physics and own generation of class i (docs/storage-game.md).
  const StoragePhysics& physics(std::size_t i) const { return physics_[static_cast<std::size_t>(kind(i).physics)]; }
  /// True when every action of class i moves b to b + d − c surely and costs nothing (the
  /// ideal storage of docs/model.md 2.4 without own generation); solvers may use that structure.
  bool ideal_storage(std::size_t i) const { return kind(i).ideal; }
  /// Own generation g_i at stage game (t, l).
  double own_generation(std::size_t i, int t, int l) const { return physics(i).own_generation(t, energy(t, l)); }

  /// Feasible actions of class i at level b of stage game (t, l): local indices
  /// k = 0..action_count(i, t, l, b)−1, ordered by d, then c.
  int action_count(std::size_t i, int t, int l, int b) const {
    const ActionTable& a = table(i, t, l);
    return static_cast<int>(a.offset[static_cast<std::size_t>(b) + 1] - a.offset[static_cast<std::size_t>(b)]);
  }
  StorageAction action(std::size_t i, int t, int l, int b, int k) const {
    const ActionTable& a = table(i, t, l);
    const std::size_t j = a.offset[static_cast<std::size_t>(b)] + static_cast<std::size_t>(k);
    return {a.demand[j], a.consumption[j]};
  }
  /// The next storage level of action k as a lottery (ideal storage: {b + d − c, 0}).
  StorageTransition transition(std::size_t i, int t, int l, int b, int k) const {
    const ActionTable& a = table(i, t, l);
    return a.next[a.offset[static_cast<std::size_t>(b)] + static_cast<std::size_t>(k)];
  }
  /// The reward offset of action k: throughput and holding costs, ≥ 0, subtracted from the
  /// stage reward H(c) − P·d (0 for ideal storage).
  double action_cost(std::size_t i, int t, int l, int b, int k) const {
    const ActionTable& a = table(i, t, l);
    return a.cost[a.offset[static_cast<std::size_t>(b)] + static_cast<std::size_t>(k)];
  }
  /// Everything action k does to the battery: flows, losses, costs, E[b'].
  const StorageStep& action_step(std::size_t i, int t, int l, int b, int k) const {
    const ActionTable& a = table(i, t, l);
    return a.step[a.offset[static_cast<std::size_t>(b)] + static_cast<std::size_t>(k)];
  }
  /// The same for all actions at level b at once (action_count entries each), for inner loops.
  const std::int32_t* demands(std::size_t i, int t, int l, int b) const {
    const ActionTable& a = table(i, t, l);
    return a.demand.data() + a.offset[static_cast<std::size_t>(b)];
  }
  const std::int32_t* consumptions(std::size_t i, int t, int l, int b) const {
    const ActionTable& a = table(i, t, l);
    return a.consumption.data() + a.offset[static_cast<std::size_t>(b)];
  }
  const StorageTransition* transitions(std::size_t i, int t, int l, int b) const {
    const ActionTable& a = table(i, t, l);
    return a.next.data() + a.offset[static_cast<std::size_t>(b)];
  }
  const double* action_costs(std::size_t i, int t, int l, int b) const {
    const ActionTable& a = table(i, t, l);
    return a.cost.data() + a.offset[static_cast<std::size_t>(b)];
  }
  /// What an action does to the battery depends on its net purchase j = d − c only (the flow
  /// into the terminal is j + g): the feasible j at level b form the interval
  /// [j_low, j_high], and action (d, c) is feasible iff d − c is in it (and c ∈ 0..cmax).
  /// `next` and `cost` per j − j_low: the same lottery and cost as transition / action_cost.
  struct NetFlows {
    std::int32_t j_low = 0, j_high = -1;
    const StorageTransition* next = nullptr;
    const double* cost = nullptr;
  };
  NetFlows net_flows(std::size_t i, int t, int l, int b) const {
    const ActionTable& a = table(i, t, l);
    const std::size_t o = a.flow_offset[static_cast<std::size_t>(b)];
    const auto size = static_cast<std::int32_t>(a.flow_offset[static_cast<std::size_t>(b) + 1] - o);
    const std::int32_t low = a.flow_low[static_cast<std::size_t>(b)];
    return {low, low + size - 1, a.flow_next.data() + o, a.flow_cost.data() + o};
  }
  /// Actions of class i at stage game (t, l) summed over its storage levels.
  std::size_t actions_per_stage(std::size_t i, int t, int l) const { return table(i, t, l).offset.back(); }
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
    return probability_base_[i] + kind(i).stage_offset[static_cast<std::size_t>(t * L_ + l)] +
           table(i, t, l).offset[static_cast<std::size_t>(b)];
  }
  std::size_t probabilities() const { return probability_base_.back(); }
  /// Action probabilities of class i over all its states (from probability_index(i, 0, 0, 0)).
  std::size_t class_probabilities(std::size_t i) const { return kind(i).stage_offset.back(); }
  /// Action probabilities of classes [first, last) together (first ≤ last ≤ classes()).
  std::size_t probabilities_of(std::size_t first, std::size_t last) const {
    return probability_base_[last] - probability_base_[first];
  }
  /// Index of level b of class i in a flat per-class distribution over storage levels.
  std::size_t level_index(std::size_t i, int b) const { return level_base_[i] + static_cast<std::size_t>(b); }
  std::size_t level_entries() const { return level_base_.back(); }
  /// Number of nodes of the tree of renewable-path prefixes with positive probability
  /// (Σ_t of the reachable paths of length t), saturated at `cap`.
  std::uint64_t tree_nodes(std::uint64_t cap) const;

 private:
  StorageGame() = default;  // window()
  /// The feasible actions of one kind at one own-generation value, per level b.
  struct ActionTable {
    std::vector<std::size_t> offset;  ///< start of level b's actions; bmax + 2 entries
    std::vector<std::int32_t> demand, consumption;
    std::vector<StorageTransition> next;
    std::vector<double> cost;
    std::vector<StorageStep> step;
    // Per level b: the net purchases j = j_low(b)… with their lottery and cost (net_flows).
    std::vector<std::size_t> flow_offset;  ///< bmax + 2 entries
    std::vector<std::int32_t> flow_low;    ///< bmax + 1 entries
    std::vector<StorageTransition> flow_next;
    std::vector<double> flow_cost;
  };
  /// Classes with the same bounds and physics.
  struct Kind {
    std::int32_t dmin = 0, dmax = 0, bmax = 0, cmax = 0;
    std::int32_t physics = 0;               ///< index into physics_
    bool ideal = true;                      ///< see ideal_storage()
    std::vector<std::int32_t> table;        ///< action table per stage game s (one entry if shared)
    std::vector<std::size_t> stage_offset;  ///< probabilities before stage game s; T·L + 1 entries
    std::int32_t max_consumption = 0;       ///< see max_consumption()
  };
  const Kind& kind(std::size_t i) const { return kinds_[static_cast<std::size_t>(kind_[i])]; }
  const ActionTable& table(std::size_t i, int t, int l) const {
    const Kind& u = kind(i);
    return action_tables_[static_cast<std::size_t>(u.table[u.table.size() == 1 ? 0 : t * L_ + l])];
  }
  /// Builds the table of kind `u` at own generation g; throws if a level has no action.
  ActionTable build_table(const Kind& u, double g, std::size_t user, int t, int l) const;
  struct KindBounds {
    std::int32_t dmin = 0, dmax = 0, bmax = 0, cmax = 0, physics = 0;
  };
  /// The kind with these bounds, added (with its action tables) if new; `user` (0-based) names the
  /// first member in messages.
  std::size_t kind_of(const KindBounds& bounds, std::size_t user);
  /// The actions of a kind per stage game (exact for ideal storage, else a bound), checked
  /// against the index limits before anything is allocated.
  std::int64_t count_actions(const Kind& kind, std::size_t user) const;
  /// The kind's action tables (one per distinct own generation value) and its stage offsets.
  void add_action_tables(Kind& kind, std::size_t user, std::int64_t actions);
  Error too_many_actions(const Kind& kind, std::size_t user) const;

  std::size_t users_ = 0;
  std::size_t class_offset_ = 0, whole_classes_ = 0, whole_users_ = 0;  // a window's (0, 0: whole)
  bool window_ = false;                                                 // cut by window()
  int T_ = 0, L_ = 0;
  RenewableChain chain_;
  std::vector<double> a_, b_;
  std::vector<Kind> kinds_;
  std::vector<ActionTable> action_tables_;
  std::vector<StoragePhysics> physics_;
  // Per class.
  std::vector<std::int64_t> count_;
  std::vector<std::size_t> first_user_;
  std::vector<std::uint64_t> stream_key_;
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
/// Whether a loop over the classes of `game` runs in parallel: from kParallelUsers classes on, or
/// from two on when they have kParallelPairs (state, action) pairs in all (few large classes, as the
/// value-of-storage scenario's 20). Each class's work is its own, so the results do not change.
inline bool threads_over_classes(const StorageGame& game) {
  return static_cast<std::int64_t>(game.classes()) >= kParallelUsers ||
         (game.classes() >= 2 && game.probabilities() >= kParallelPairs);
}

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

/// The lifted G2 equilibrium (docs/model.md 3.5) per class: a(t, e, b) = (d*(t, e), d*(t, e) + y(b) + ĝ)
/// with y(b) the whole units the battery delivers at b (b for ideal storage) and ĝ own
/// generation in whole units. `demands` is over users, as DemandGameSolution::demands.
/// Throws smg::Error unless the population is liftable (require_liftable) and every class's
/// members have the same demands (else build the game with UserClasses::PerUser).
PurePolicy lifted_policy(const StorageGame& game, const Population& users, const DemandProfile& demands);

/// Local index of action (d, c) at level b of stage game (t, l) of class i, or −1 if it is
/// not feasible.
int find_action(const StorageGame& game, std::size_t i, int t, int l, int b, std::int32_t d, std::int32_t c);

}  // namespace smg
