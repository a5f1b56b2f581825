#pragma once
// smg learn: the storage game G1 learned by fictitious play with MDP best responses
// (docs/model.md 4.6), NashConv at the checkpoints, and the final policy evaluated.

#include <cstdint>
#include <optional>
#include <string>

#include "smg/app/progress.hpp"
#include "smg/model/scenario.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/fictitious_play.hpp"

namespace smg::app {

struct LearnSettings {
  std::int64_t iterations = 1000;       ///< FP iterations K ≥ 1
  std::optional<std::uint64_t> seed;    ///< sampled episodes and Monte Carlo; default the scenario's [solver] seed
  std::string variant = "sampled";      ///< "sampled" (one sampled episode per iteration) or "expected"
  std::string averaging = "per-state";  ///< "per-state" (docs/model.md 4.6) or "reach-weighted" (FictitiousPlayOptions)
  /// NashConv every k iterations; 0 log-spaced; −1 every iteration if the path tree has
  /// ≤ 10^4 nodes, else log-spaced (FictitiousPlayOptions::checkpoint_every).
  std::int64_t checkpoint_every = -1;
  std::string nashconv = "auto";         ///< best responses: "auto", "tree", "markov" or "none"
  std::uint64_t node_limit = 1'000'000;  ///< largest path tree evaluated exactly
  std::int64_t samples = 10'000;         ///< Monte Carlo paths when the tree is too large (≥ 2)
  double policy_step_exponent = 1;       ///< ρ in α_k = k^−ρ, in (1/2, 1]
  double belief_step_exponent = 1;       ///< ρ in β_k = k^−ρ, in (1/2, 1]

  /// Throws SettingsError naming the field.
  void validate() const;
  /// The library options on `scenario` (the seed resolved).
  FictitiousPlayOptions fictitious_play_options(const Scenario& scenario) const;
  EvaluationOptions evaluation_options(const Scenario& scenario) const;
};

struct LearnResult {
  StorageGame game;
  FictitiousPlayResult learning;
  ProfileEvaluation evaluation;  ///< of the final policy
  std::uint64_t seed = 1;        ///< the seed used
};

/// Throws SettingsError on bad settings (also when the tree NashConv is asked for a tree above
/// the node limit), smg::Error naming the scenario's file when its storage game is not valid.
LearnResult learn(const Scenario& scenario, const LearnSettings& settings = {}, const ProgressCallback& progress = {});

}  // namespace smg::app
