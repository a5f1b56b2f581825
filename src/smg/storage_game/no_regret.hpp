#pragma once
// No-regret learning for the storage game G1 ("cce"): regret matching (Hart, Mas-Colell 2000)
// per class and private state (t, e, b) on the MDPs' Q-values, whose empirical distribution of
// joint play is an approximate coarse correlated equilibrium (docs/model.md 2.6, 4.9):
//   start      π⁰ uniform over the feasible actions at every (t, e, b) (or a warm start), R⁰ = 0;
//   iteration  k = 1, 2, …:
//     aggregate  E[D_−i^t | e^t = e] of a member of every class under π^{k−1} (exact, by forward
//                propagation, as OMD);
//     Q-values   per class Q^{π^{k−1}}(t, e, b, a) of the MDP against it (mdp_policy_q_values);
//     regrets    R^k(s, a) = R^{k−1}(s, a) + Q(s, a) − Σ_a' π^{k−1}(s, a')·Q(s, a');
//     play       π^k(s, a) ∝ max(R^k(s, a), 0), uniform where no regret is positive.
// With linear averaging (`averaging`) π^j weighs j + 1 and the regrets are floored at 0 after
// every update (regret matching+, Tammelin 2014; the weighted bound: Tammelin et al. 2015): its
// weighted average regret is O(1/√k), and the start's weight falls like 1/k² instead of 1/k.
// By the performance-difference lemma a class's regret against any fixed Markov deviation is
// Σ_s d^σ(s)·R^k(s, σ(s)) (its MDP's transitions do not depend on the others), so per-state
// regret matching is no-regret: its average regret falls like O(1/√k).
// "The CCE gap at iteration k" is that of the mixture of π⁰..π^k (cce_gap.hpp); the policy
// handed back is the average policy: per state the π^j(s, ·) weighted by the mixture's weight
// times the class's Pr(t, e, b) under π^j (its state-action frequencies are the mixture's), π^k where no π^j
// reaches the state. Deterministic: no seed. Per-class loops run through parallel_for.

#include <cstdint>
#include <optional>
#include <vector>

#include "smg/storage_game/information_relaxation.hpp"
#include "smg/storage_game/nash_conv.hpp"
#include "smg/storage_game/storage_game.hpp"
#include "smg/storage_game/storage_learning.hpp"

namespace smg {

/// How the run weighs its profiles π⁰..π^k, in the mixture and in the average policy.
enum class CceAveraging {
  Uniform,  ///< "uniform": every profile 1, regret matching (the textbook empirical distribution)
  Linear,   ///< "linear" (default): π^j has weight j + 1, regret matching+ (regrets floored at 0; CFR+'s pairing)
};
inline constexpr EnumTable<CceAveraging, 2> kCceAveragings{
    {{{CceAveraging::Uniform, "uniform"}, {CceAveraging::Linear, "linear"}}}};

struct NoRegretOptions {
  std::int64_t iterations = 1000;  ///< K ≥ 1 (default 1000)
  /// Linear (default) or uniform weights (docs/model.md 4.9).
  CceAveraging averaging = CceAveraging::Linear;
  /// Checkpoints (CCE gap and tracked probabilities), as FictitiousPlayOptions::checkpoint_every:
  /// k > 0 every k iterations, 0 log-spaced, −1 (default) every iteration when the path tree has
  /// at most 10^4 nodes, else log-spaced. Iteration 0 and the last are always included.
  std::int64_t checkpoint_every = -1;
  /// Compute the CCE gap at the checkpoints (default true). It needs every iteration's profile:
  /// a path-tree walk (history tree) or a lattice pass (Markov MDP) per iteration.
  bool cce_gap = true;
  /// The CCE gap's best responses (as NashConv's: history tree, Markov MDP) and node limit. Auto
  /// (default) takes the tree only up to 10^4 nodes (a tree walk every iteration), else the MDP.
  NashConvOptions cce_gap_options;
  /// Stop at the first checkpoint whose CCE gap (mean per user) ≤ this (> 0; needs `cce_gap`).
  /// Unset (default): run all `iterations`.
  std::optional<double> cce_gap_tolerance;
  /// The information-relaxation bound on the CCE gap of the final mixture (MixtureRelaxation:
  /// every iteration's profile walked along the bound's paths; penalty none), into
  /// StorageLearning::cce_gap_bound: the certificate where the tree is too big. Unset (default): none.
  std::optional<RelaxationBoundOptions> cce_gap_bound;
  /// As FictitiousPlayOptions::tracked (the average policy's probabilities are recorded).
  std::vector<TrackedState> tracked;
  /// Warm start: π⁰ (must fit the game); empty (default): uniform. NoRegretSolver::learn sets it.
  Policy initial_policy;
};

/// Regret matching on `game`. Throws SettingsError naming the option, smg::Error naming
/// `iterations` when the run would not fit in memory.
StorageLearning no_regret_learning(const StorageGame& game, const NoRegretOptions& options = {},
                                   const StorageCallbacks& callbacks = {});

/// Regret matching as a StorageSolver ("cce"). Its checkpoints are CCE gaps
/// (StorageLearning::cce_gap; `callbacks.checkpoint`, which takes NashConv points, is not called).
class NoRegretSolver final : public StorageSolver {
 public:
  explicit NoRegretSolver(NoRegretOptions options) : options_(std::move(options)) {}
  StorageAlgorithm algorithm() const override { return StorageAlgorithm::NoRegret; }
  std::int64_t checkpoint_count(const StorageGame& game) const override;
  /// A warm `start` replaces the options' initial_policy (beliefs and step offset are not used).
  StorageLearning learn(const StorageGame& game, const StorageStart& start = {},
                        const StorageCallbacks& callbacks = {}) const override;
  const NoRegretOptions& options() const { return options_; }

 private:
  NoRegretOptions options_;
};

}  // namespace smg
