#pragma once
// smg learn: the storage game G1 learned by fictitious play with MDP best responses
// (docs/model.md 4.6), NashConv at the checkpoints, and the final policy evaluated.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "smg/app/option_table.hpp"
#include "smg/app/progress.hpp"
#include "smg/leader/cce_band.hpp"
#include "smg/model/scenario.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/information_relaxation.hpp"
#include "smg/storage_game/storage_solver.hpp"

namespace smg::app {

/// smg learn's settings. A default that the algorithm's options also have is taken from them
/// (FictitiousPlayOptions, NashConvOptions, EvaluationOptions): one value, written once; what
/// each field means and allows is its row in learn_options().
struct LearnSettings {
  std::string algorithm = std::string(kStorageAlgorithms.name(StorageSolverOptions{}.algorithm));
  std::int64_t iterations = FictitiousPlayOptions{}.iterations;  ///< FP iterations K ≥ 1
  std::optional<std::uint64_t> seed;  ///< sampled episodes and Monte Carlo; default the scenario's [solver] seed
  std::string variant = std::string(kFictitiousPlayVariants.name(FictitiousPlayOptions{}.variant));
  std::string averaging = std::string(kFictitiousPlayAveragings.name(FictitiousPlayOptions{}.averaging));
  /// NashConv every k iterations; 0 log-spaced; −1 every iteration if the path tree has
  /// ≤ 10^4 nodes, else log-spaced (FictitiousPlayOptions::checkpoint_every).
  std::int64_t checkpoint_every = FictitiousPlayOptions{}.checkpoint_every;
  std::string nashconv = "auto";                            ///< best responses: "auto", "tree", "markov" or "none"
  std::uint64_t node_limit = NashConvOptions{}.node_limit;  ///< largest path tree evaluated exactly
  /// Monte Carlo paths (when the tree is too large): 0 (default) chooses the count for `relative_error`, at
  /// most `max_samples`; a count ≥ 2 draws exactly that many.
  std::int64_t samples = 0;
  /// Target of the chosen count: standard errors of U and of the mean value.
  double relative_error = EvaluationOptions{}.relative_error;
  /// Cap of the chosen count: 0 (default) matches the evaluation's cost to the learning's, K paths (one path
  /// through every class costs about one FP iteration, bench/README.md), at least 128; else ≥ 128.
  std::int64_t max_samples = 0;
  /// Seconds: stop at the first checkpoint after this much learning (0: no limit).
  double time_limit = FictitiousPlayOptions{}.time_limit;
  double policy_step_exponent = FictitiousPlayOptions{}.policy_step_exponent;  ///< ρ in α_k = k^−ρ, in (1/2, 1]
  double belief_step_exponent = FictitiousPlayOptions{}.belief_step_exponent;  ///< ρ in β_k = k^−ρ, in (1/2, 1]
  double omd_learning_rate = MirrorDescentOptions{}.learning_rate;             ///< OMD's step η > 0
  /// How cce weighs its profiles: "uniform" (regret matching) or "linear" (regret matching+).
  std::string cce_averaging = std::string(kCceAveragings.name(NoRegretOptions{}.averaging));
  /// The CCE band of the game (leader/cce_band.hpp, algorithm cce only): "true", "false" or "auto"
  /// (on when no class has a battery, the scenario has leader costs and every stage game has at most
  /// kCceBandAutoJointActions joint actions; "true" allows up to kCceBandMaxJointActions).
  std::string cce_band = "auto";
  /// Users (1-based) whose classes' action probabilities are recorded
  /// (learn/action_probabilities.csv); unset: the classes whose policy changes the most, every
  /// storage class among them (storage_game/tracked_users.hpp), at most max(4, storage
  /// classes) and 8.
  std::optional<std::vector<std::size_t>> track_users;
  /// The final policy's NashConv bound (app/evaluate.hpp add_bound_options): "none" or
  /// "information-relaxation", its paths and penalty; sampled paths with the resolved seed.
  std::string bound = std::string(kNashConvBounds.name(NashConvBound::None));
  std::int64_t bound_samples = RelaxationBoundOptions{}.samples;
  std::string bound_penalty = std::string(kRelaxationPenalties.name(RelaxationBoundOptions{}.penalty));
  /// The run's journal, to save its state after its checkpoints and to resume from one
  /// (storage_game/learning_journal.hpp; the CLI keeps it in DIR.smg-journal). Not an option:
  /// no row in learn_options(). A resumed run's `time_limit` counts the learning of every run
  /// before it too (the time left, not a fresh limit).
  StorageJournal journal;

  /// Throws SettingsError naming the field: learn_options()'s bounds and choices, then the
  /// evaluation's and track_users.
  void validate() const;
  /// The library options: on `scenario` (the seed resolved from it), and of the final evaluation with that seed.
  FictitiousPlayOptions fictitious_play_options(const Scenario& scenario) const;
  /// OMD's options (MirrorDescentOptions; no tracked states, no warm start).
  MirrorDescentOptions mirror_descent_options() const;
  /// Regret matching's options ("cce": NoRegretOptions; `nashconv` chooses the CCE gap's class).
  NoRegretOptions no_regret_options() const;
  /// The solver's options: the algorithm and its options on `scenario`.
  StorageSolverOptions storage_solver_options(const Scenario& scenario) const;
  EvaluationOptions evaluation_options(std::uint64_t resolved_seed) const;
};

struct LearnResult {
  StorageGame game;
  StorageAlgorithm algorithm = StorageAlgorithm::FictitiousPlay;  ///< the solver that learned
  StorageLearning learning;
  ProfileEvaluation evaluation;      ///< of the final policy
  std::uint64_t seed = 1;            ///< the seed used
  FictitiousPlayOptions options;     ///< the solver's, resolved (no progress callback; `tracked` as run)
  MirrorDescentOptions omd_options;  ///< OMD's (used when `algorithm` is omd)
  NoRegretOptions cce_options;       ///< regret matching's (used when `algorithm` is cce)
  EvaluationOptions evaluation_options;
  std::vector<std::size_t> tracked_classes;             ///< 0-based classes with traces in `learning`
  std::optional<std::vector<std::size_t>> track_users;  ///< as given by the settings, sorted (unset: chosen by change)
  std::optional<RelaxationBound> bound;                  ///< of the final policy, unless bound = "none"
  std::optional<RelaxationBoundOptions> bound_options;  ///< as used
  /// The band of U over the game's per-stage CCEs (cce_band), if computed; `evaluation` is the
  /// aggregator's view under the learned CCE.
  std::optional<GameCceBand> cce_band;
};

/// The options of smg learn (app/option_table.hpp): every field but track_users, with its default
/// above.
const OptionTable<LearnSettings>& learn_options();

/// Throws SettingsError on bad settings (also when the tree NashConv is asked for a tree above
/// the node limit), smg::Error naming the scenario's file when its storage game is not valid.
LearnResult learn(const Scenario& scenario, const LearnSettings& settings = {}, const ProgressCallback& progress = {});

}  // namespace smg::app
