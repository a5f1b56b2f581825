#pragma once
// Online mirror descent (OMD) for the storage game G1 on classes of identical users (Perolat,
// Laurière, Elie, Geist, Pietquin 2021, "Scaling up mean field games with online mirror
// descent"; OpenSpiel's open_spiel/python/mfg/algorithms/mirror_descent.py):
//   start      y⁰ = 0, π⁰ = softmax(y⁰) uniform over the feasible actions at every (t, e, b);
//              a warm start (StorageStart) gives π⁰ and y⁰ = log max(π⁰, 10⁻³⁰⁰ … clipped);
//   iteration  k = 1, 2, …:
//     aggregate  the exact E[D_−i^t | e^t = e] of a member of every class under π^{k−1} at every
//                reachable (t, e), by forward propagation of each class's Pr(e, b) and the
//                DemandExchange (as FP's expected variant, with the mixed policy);
//     Q-values   per class, Q^{π^{k−1}}(t, e, b, (d, c)) of the MDP (docs/model.md 4.5) against
//                that aggregate (mdp_policy_q_values): the policy's values, not the optimum;
//     update     y^k = y^{k−1} + η·Q, π^k = softmax(y^k) over the feasible actions at every (t, e, b).
// The step η is constant (Perolat et al.'s choice). "NashConv at iteration k" is that of π^k;
// iteration 0 is the start. Deterministic: no seed. The per-class loops run through
// parallel_for (util/parallel_for.hpp), the sums over classes through the DemandExchange.

#include <cstdint>
#include <optional>
#include <vector>

#include "smg/storage_game/nash_conv.hpp"
#include "smg/storage_game/storage_game.hpp"
#include "smg/storage_game/storage_learning.hpp"

namespace smg {

struct MirrorDescentOptions {
  std::int64_t iterations = 1000;  ///< K ≥ 1 (default 1000)
  /// η > 0, finite: y ← y + η·Q every iteration (default 5). Q is in the scenario's money per
  /// user, so η scales with 1 / money: too large and the policy jumps to the best response
  /// (and may cycle), too small and it crawls.
  double learning_rate = 5;
  /// Checkpoints (NashConv and tracked probabilities), as FictitiousPlayOptions::checkpoint_every:
  /// k > 0 every k iterations, 0 log-spaced, −1 (default) every iteration when the path tree has
  /// at most 10^4 nodes, else log-spaced. Iteration 0 and the last are always included.
  std::int64_t checkpoint_every = -1;
  bool nashconv = true;  ///< compute NashConv at the checkpoints (default true)
  NashConvOptions nashconv_options;
  /// Stop at the first checkpoint whose NashConv ≤ this (> 0; needs `nashconv`). Unset
  /// (default): run all `iterations`.
  std::optional<double> nashconv_tolerance;
  /// As FictitiousPlayOptions::tracked. Default (empty): classes 1..min(classes, 8), every stage,
  /// the likeliest level at t, every b.
  std::vector<TrackedState> tracked;
  /// Warm start: π⁰ (must fit the game); empty (default): uniform. MirrorDescentSolver::learn sets it.
  Policy initial_policy;
  /// As FictitiousPlayOptions::shard: each process of a run of several keeps only its classes.
  bool shard = false;
};

/// OMD on `game`. Throws SettingsError naming the option, smg::Error naming `iterations` when
/// the run's checkpoints would not fit in memory.
StorageLearning mirror_descent(const StorageGame& game, const MirrorDescentOptions& options = {},
                               const StorageCallbacks& callbacks = {});

/// OMD as a StorageSolver ("omd").
class MirrorDescentSolver final : public StorageSolver {
 public:
  explicit MirrorDescentSolver(MirrorDescentOptions options) : options_(std::move(options)) {}
  StorageAlgorithm algorithm() const override { return StorageAlgorithm::MirrorDescent; }
  std::int64_t checkpoint_count(const StorageGame& game) const override;
  /// A warm `start` replaces the options' initial_policy (its beliefs and step offset are not used:
  /// the step is constant).
  StorageLearning learn(const StorageGame& game, const StorageStart& start = {},
                        const StorageCallbacks& callbacks = {}) const override;
  const MirrorDescentOptions& options() const { return options_; }

 private:
  MirrorDescentOptions options_;
};

}  // namespace smg
