#pragma once
// An upper bound on every class's best-deviation gain by information relaxation (Brown, Smith
// & Sun 2010, "Information relaxations and duality in stochastic dynamic programs";
// docs/model.md 4.8). A deviator who also sees the whole renewable path ω = (e¹..e^T) in advance
// can do no worse than with any non-anticipative (history-dependent) deviation. Given ω, the
// others play π and their storage processes do not depend on the deviator, so at stage t it
// faces m_−i^t(ω) = E[D_−i^t | e¹..e^t] (forward propagation of each class's storage
// distribution along ω, as the path tree), and the price is affine in D_−i: its problem is a
// DP over its own storage only,
//   W_t^ω(b) = max_k [ H(c_k) − cost_k − (a_t·(d_k + m_−i^t(ω)) + b_t)·d_k − z_t + E_{b'|k} W_{t+1}^ω(b') ],
// W_{T+1} = 0, with a penalty z_t of mean zero under every non-anticipative deviation:
//   z_t = E_{b'|k} [ V̂_{t+1}(e^{t+1}, b') − Σ_{e'} q̂^t(e' | e^t)·V̂_{t+1}(e', b') ]
// for a value-function approximation V̂ (here the Markov MDP best response's, docs/model.md 4.5,
// against m_−i(t, e) = E[D_−i^t | e^t = e]; "none": z = 0). Then
//   gain_i ≤ UB_i = E_ω[ W_1^ω(b_i¹) − V_i^ω(π) ],
// V_i^ω(π) the class's expected payoff along ω under π (so E_ω V_i^ω = V_i(π)). With V̂ the
// deviator's true value function the bound is tight path by path (when m_−i depends on (t, e)
// only, the Markov value is the true one). The expectation over ω is exact (every
// positive-probability path, weighted by its probability) when there are few paths, else a
// mean over sampled paths with its standard error: a statistical certificate, one-sided at
// about 97.7 % as mean + 2·SE. Sampled, two zero-mean control variates (V̂_1's surprise at
// t = 1 and, in V_i^ω, the surprises of π's own Markov value along ω) remove most of the
// paths' variance without changing any expectation. Cost O(paths·T·n·B·A) for n classes,
// B levels, A actions.

#include <cstdint>
#include <string>
#include <vector>

#include "smg/storage_game/storage_game.hpp"
#include "smg/util/enum_table.hpp"

namespace smg {

class PacketWriter;  // util/packet.hpp
class PacketReader;
class ProcessGroup;  // util/process_group.hpp
struct ClassShards;  // class_shards.hpp

/// An upper bound on NashConv beside it (none, or by information relaxation).
enum class NashConvBound { None, InformationRelaxation };
inline constexpr EnumTable<NashConvBound, 2> kNashConvBounds{
    {{{NashConvBound::None, "none"}, {NashConvBound::InformationRelaxation, "information-relaxation"}}}};

/// The penalty's value function V̂.
enum class RelaxationPenalty { Markov, None };
inline constexpr EnumTable<RelaxationPenalty, 2> kRelaxationPenalties{
    {{{RelaxationPenalty::Markov, "markov"}, {RelaxationPenalty::None, "none"}}}};

/// How the expectation over renewable paths is taken.
enum class RelaxationPaths {
  Auto,       ///< every path when there are at most `samples` of them, else `samples` sampled
  Enumerate,  ///< every positive-probability path (exact)
  Sample,     ///< `samples` sampled paths (statistical)
};

struct RelaxationBoundOptions {
  RelaxationPenalty penalty = RelaxationPenalty::Markov;
  RelaxationPaths paths = RelaxationPaths::Auto;
  /// Paths sampled (≥ 2), and with Auto the most paths enumerated. Default 1000.
  std::int64_t samples = 1000;
  /// Seed of the sampled paths: the same paths as Monte Carlo evaluation with this seed.
  std::uint64_t seed = 1;

  /// Throws SettingsError naming the field (samples).
  void validate() const;
};

/// The one-sided confidence of a sampled bound's mean + 2·SE (normal approximation).
inline constexpr double kRelaxationConfidenceLevel = 0.977;

/// UB_i per class and the NashConv bound (docs/model.md 2.5) made of them.
struct RelaxationBound {
  std::vector<double> gains;                 ///< UB_i ≥ V_i(BR_i, π_−i) − V_i(π), per member of class i
  std::vector<double> gain_standard_errors;  ///< per class; 0 when exact
  std::vector<double> relaxed_values;        ///< E_ω W_1^ω(b_i¹) ≥ V_i(BR_i, π_−i)
  std::vector<double> values;                ///< V_i(π) on the same paths (exact when enumerated)
  double sum_over_users = 0;                 ///< Σ_i count_i·UB_i
  double mean_per_user = 0;                  ///< sum_over_users / n: bounds NashConv per user
  double standard_error = 0;                 ///< of mean_per_user; 0 when exact
  std::uint64_t paths = 0;                   ///< paths enumerated or sampled
  std::uint64_t seed = 0;                    ///< of the sampled paths (as given when exact)
  bool exact = true;                         ///< every path enumerated
  std::string penalty = "markov";            ///< "markov", "none" or "given" (explicit V̂)
  /// What it bounds: "NashConv" of a policy (information_relaxation_bound) or "CCE gap" of a
  /// mixture (MixtureRelaxation), the names of StorageLearning's certificates.
  std::string bounds = "NashConv";
  double seconds = 0;

  /// mean_per_user + 2·standard_error: a one-sided bound at about 97.7 % (normal approximation)
  /// when sampled, the bound itself when exact.
  double confidence_bound() const { return mean_per_user + 2 * standard_error; }
  /// "information relaxation (exact, 8 paths, penalty markov)" or "(sampled, 1000 paths, seed 1, …)".
  std::string method_name() const;
};

/// V̂ per class: flat over (t·L + l)·(bmax_i + 1) + b, T·L·(bmax_i + 1) entries.
using ValueFunctions = std::vector<std::vector<double>>;

/// The Markov MDP best response's value functions (docs/model.md 4.5) against
/// m_−i(t, e) = E[D_−i^t | e^t = e] under `policy` (the lattice).
ValueFunctions markov_value_functions(const StorageGame& game, const Policy& policy);

/// Number of renewable paths (e¹..e^T) with positive probability, saturated at `cap`.
std::uint64_t renewable_paths(const StorageGame& game, std::uint64_t cap);

/// The bound with the penalty of `options`. On a window of the game (StorageGame::window, one
/// per process, the windows tiling the game in rank order) a collective: each process walks its
/// classes along the same paths; the totals over classes along each path (m_−i^t(ω)), the users'
/// mean gain per path and Σ_i count_i·UB_i continue the processes before in class order
/// (in_rank_order), so the per-class parts are the window's and every number has the bits of
/// the whole game's bound (share_class_bound gathers the per-class parts).
RelaxationBound information_relaxation_bound(const StorageGame& game, const Policy& policy,
                                             const RelaxationBoundOptions& options = {});
/// The bound with the penalty of the given V̂ (any finite V̂ gives a valid bound; `penalty` is "given").
RelaxationBound information_relaxation_bound(const StorageGame& game, const Policy& policy,
                                             const RelaxationBoundOptions& options, const ValueFunctions& penalty);

/// Collective: the bounds of the processes' windows (information_relaxation_bound on each
/// process's classes, `shards`) made the whole game's: every class's gain, standard error,
/// relaxed value and value, from the process holding it, to every process.
void share_class_bound(const ProcessGroup& group, const ClassShards& shards, RelaxationBound& bound);

/// The same relaxation for the CCE gap of a mixture of profiles π¹..π^K with weights w_k
/// (cce_gap.hpp; docs/model.md 4.8, "the CCE gap"): the paths ω are fixed when it is made
/// (every path, or `samples` drawn with `seed` as Monte Carlo draws them), each added profile's
/// walk along every path adds w_k·m_−i^{k,t}(ω) and w_k·V_i^{k,ω} to per-path sums (so a
/// learning run adds one profile per iteration without storing it), and the bound's deviator
/// faces, along ω, the mixture's mean E_k[m_−i^{k,t}(ω)]:
///   gap_i ≤ UB_i = E_ω[ W_1^ω − E_k V_i^{k,ω} ],
/// W^ω the relaxed DP against that mean. Penalty none only (a Markov V̂ of the mixture is not
/// built: SettingsError "bound_penalty"). Exact when every path is enumerated, else statistical.
class MixtureRelaxation {
 public:
  /// Throws SettingsError naming `samples` or `bound_penalty`, smg::Error when the per-path sums
  /// would not fit in memory.
  MixtureRelaxation(const StorageGame& game, const RelaxationBoundOptions& options);
  /// One more profile of the mixture, with weight w > 0 (default 1).
  void add(const Policy& profile, double weight = 1);
  std::int64_t size() const { return profiles_; }
  /// The per-path sums as bytes (util/packet.hpp), for a learning run's journal; `restore` reads
  /// them into a MixtureRelaxation made with the same game and options (the same paths).
  void save(PacketWriter& out) const;
  void restore(PacketReader& in);
  /// The bound on each class's CCE gain of the mixture added so far (at least one profile):
  /// `gains` bound gap_i, `values` are E_k V_i(π^k) on the paths, mean_per_user bounds the
  /// CCE gap per user.
  RelaxationBound bound() const;

 private:
  const StorageGame& game_;
  RelaxationBoundOptions options_;
  bool exact_ = true;
  std::vector<int> levels_;          ///< path-major: levels_[p·T + t]
  std::vector<double> path_weight_;  ///< its probability (enumerated) or 1 (sampled)
  std::vector<double> others_;       ///< Σ_k w_k·m_−i^{k,t}(ω_p), [(p·T + t)·n + i]
  std::vector<double> values_;       ///< Σ_k w_k·V_i^{k,ω_p}, [p·n + i]
  double weight_ = 0;
  std::int64_t profiles_ = 0;
};

}  // namespace smg
