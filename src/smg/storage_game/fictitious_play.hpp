#pragma once
// Decentralised fictitious play with MDP best responses (docs/model.md 4.6, source Algorithm 2) for
// the storage game G1; needs no potential structure and works with any utility H_i.
// Run on classes of identical users (StorageGame): members of a class start identical, get
// identical beliefs and take identical best responses (ties to the lowest action), in both
// variants, so they stay identical; one policy, belief and MDP per class, and a member's
// others are the count − 1 other members plus every other class, weighted by counts.
//   start      π¹ uniform over the feasible actions at every (t, e, b); each user's belief
//              about the others' total demand uniform, so its mean is the midpoint
//              (Σ_{j≠i} dmin_j + Σ_{j≠i} dmax_j)/2 at every (t, e);
//   iteration  k = 1, 2, …: every user solves its MDP (docs/model.md 4.5) against its belief mean →
//              pure π̃^k; then
//     sampled  (the source's algorithm) all play one episode with π̃^k (chain sampled from p¹
//              with the seed, b = b¹); each user observes D_−i^t at the visited (t, e^t) and
//              updates m_i(t, e^t) ← (1 − β_{k+1})·m_i + β_{k+1}·D_−i^t; unvisited (t, e) keep
//              their belief (members of a class play the same deterministic actions on the
//              one path, so they observe the same D_−i: one episode per class);
//     expected (deterministic variant) the same update with the exact E[D_−i^t | e^t = e]
//              under π̃^k at every reachable (t, e), instead of one sampled episode;
//   policy     π^{k+1} = (1 − α_{k+1})·π^k + α_{k+1}·π̃^k at every (t, e, b);
//   steps      α_k = k^−ρα, β_k = k^−ρβ with ρ ∈ (1/2, 1] (Σα = ∞, Σα² < ∞); default 1/k.
// "NashConv at iteration k" is that of π^{k+1}, the average after k iterations; iteration 0
// is the uniform start. The per-iteration sums over classes pass through a DemandExchange
// (demand_exchange.hpp), the per-class loops through parallel_for (util/parallel_for.hpp).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "smg/storage_game/nash_conv.hpp"
#include "smg/storage_game/storage_game.hpp"
#include "smg/storage_game/storage_learning.hpp"
#include "smg/util/enum_table.hpp"

namespace smg {

enum class FictitiousPlayVariant { Sampled, Expected };
inline constexpr EnumTable<FictitiousPlayVariant, 2> kFictitiousPlayVariants{
    {{{FictitiousPlayVariant::Sampled, "sampled"}, {FictitiousPlayVariant::Expected, "expected"}}}};
/// How π^{k+1} averages π^k and π̃^k (see FictitiousPlayOptions::averaging).
enum class FictitiousPlayAveraging { PerState, ReachWeighted };
inline constexpr EnumTable<FictitiousPlayAveraging, 2> kFictitiousPlayAveragings{
    {{{FictitiousPlayAveraging::PerState, "per-state"}, {FictitiousPlayAveraging::ReachWeighted, "reach-weighted"}}}};
/// "per-state" or "reach-weighted"; throws smg::SettingsError naming the field `option` otherwise.
FictitiousPlayAveraging parse_fictitious_play_averaging(const std::string& name,
                                                        const std::string& option = "averaging");
std::string to_string(FictitiousPlayAveraging a);
/// "sampled" or "expected"; throws smg::SettingsError naming the field `option` otherwise.
FictitiousPlayVariant parse_fictitious_play_variant(const std::string& name, const std::string& option = "variant");
std::string to_string(FictitiousPlayVariant v);

struct FictitiousPlayOptions {
  std::int64_t iterations = 1000;                                  ///< K ≥ 1 (default 1000)
  FictitiousPlayVariant variant = FictitiousPlayVariant::Sampled;  ///< default sampled
  /// Episode sampling (default 1): the renewable path of iteration k from one stream seeded by
  /// `seed`, the storage lotteries of class c at iteration k from the counter-based stream
  /// stream_seed(seed, k, StorageGame::stream_key(c)), so that no order or partition of the
  /// classes changes a draw.
  std::uint64_t seed = 1;
  double policy_step_exponent = 1;  ///< ρα: α_k = k^−ρα (default 1)
  double belief_step_exponent = 1;  ///< ρβ: β_k = k^−ρβ (default 1)
  /// k₀ ≥ 0: iteration k steps by (k + 1 + k₀)^−ρ instead of (k + 1)^−ρ, as if k₀ iterations had
  /// been run (default 0). A warm start (initial_policy) that is already close uses k₀ > 0 so
  /// that its first steps do not throw away most of it.
  std::int64_t step_offset = 0;
  /// Checkpoints (NashConv and tracked probabilities): k > 0 every k iterations; 0
  /// log-spaced (1..10, 20..100, 200..); −1 (default) every iteration when the path tree
  /// has at most 10^4 nodes, else log-spaced. Iteration 0 and the last are always included.
  std::int64_t checkpoint_every = -1;
  bool nashconv = true;  ///< compute NashConv at the checkpoints (default true)
  NashConvOptions nashconv_options;
  /// Default (empty): classes 1..min(classes, 8), every stage t, the likeliest level at t, every b.
  std::vector<TrackedState> tracked;
  /// PerState (default, docs/model.md 4.6): π^{k+1}(s) = (1 − α)·π^k(s) + α·π̃^k(s) at every state s.
  /// ReachWeighted (as extensive-form fictitious play): the same mixture of whole strategies,
  /// as a behaviour policy: each state's two parts are weighted by how often π^k and π̃^k
  /// reach it, so that π^{k+1} plays like "π^k with probability 1 − α, else π̃^k". With
  /// storage the states a policy reaches depend on it, and only this average is the one the
  /// beliefs describe; without storage (or when both reach a state equally) they agree.
  FictitiousPlayAveraging averaging = FictitiousPlayAveraging::PerState;
  /// Warm start (e.g. from the equilibrium at neighbouring prices, leader/storage_pricing):
  /// π¹ = `initial_policy` instead of uniform, and m_i(t, e) = `initial_beliefs` (class-major
  /// n·T·L, as StorageLearning::beliefs) instead of the midpoint. Empty (default): the
  /// cold start above. A given one must fit the game. (FictitiousPlaySolver::learn sets them
  /// and step_offset from its StorageStart.)
  Policy initial_policy;
  std::vector<double> initial_beliefs;
  /// Seconds: stop at the first checkpoint reached after this much time (> 0), with the
  /// averaged policy of that checkpoint; 0 (default): no limit.
  double time_limit = 0;
  /// Stop at the first checkpoint whose NashConv ≤ this (> 0; needs `nashconv`). Unset
  /// (default): run all `iterations`.
  std::optional<double> nashconv_tolerance;
  /// Called with (iteration, iterations) after every iteration, if set.
  std::function<void(std::size_t, std::size_t)> progress;
  /// In a run of several processes (util/process_group.hpp): true keeps on each process only its
  /// classes (class_shards.hpp): their policy, beliefs, best responses and demands, and the
  /// result's (StorageLearning::sharded); NashConv at the checkpoints is then the Markov MDP's,
  /// computed by the processes together. False (default): every process ends with every class.
  /// Nothing changes in a run of one, and no number changes in any run.
  bool shard = false;
};

/// FP + MDP on `game`: the result's policy is π^{K+1}, its beliefs m_i(t, e). Throws
/// SettingsError naming the option, smg::Error naming `iterations` (or `users`) when the run's
/// checkpoints (or the game's policies) would not fit in memory.
StorageLearning fictitious_play(const StorageGame& game, const FictitiousPlayOptions& options = {},
                                const StorageCallbacks& callbacks = {});

/// FP + MDP as a StorageSolver ("fp").
class FictitiousPlaySolver final : public StorageSolver {
 public:
  explicit FictitiousPlaySolver(FictitiousPlayOptions options) : options_(std::move(options)) {}
  StorageAlgorithm algorithm() const override { return StorageAlgorithm::FictitiousPlay; }
  std::int64_t checkpoint_count(const StorageGame& game) const override;
  /// A warm `start` replaces the options' initial_policy, initial_beliefs and step_offset.
  StorageLearning learn(const StorageGame& game, const StorageStart& start = {},
                        const StorageCallbacks& callbacks = {}) const override;
  const FictitiousPlayOptions& options() const { return options_; }

 private:
  FictitiousPlayOptions options_;
};

/// The checkpoints of a schedule for K iterations (see checkpoint_every), ascending.
std::vector<std::int64_t> fictitious_play_checkpoints(std::int64_t iterations, std::int64_t every);
/// The checkpoints fictitious_play(game, options) records (checkpoint_every −1 resolved).
std::vector<std::int64_t> fictitious_play_checkpoints(const StorageGame& game, const FictitiousPlayOptions& options);
/// Their number, without allocating them.
std::int64_t fictitious_play_checkpoint_count(const StorageGame& game, const FictitiousPlayOptions& options);

}  // namespace smg
