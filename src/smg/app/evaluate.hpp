#pragma once
// smg evaluate: a stored policy of the storage game G1 evaluated (values, the leader's U,
// expected demand and price per stage game) and certified by its NashConv (docs/model.md 4.6).

#include <cstdint>
#include <optional>
#include <string>

#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/nash_conv.hpp"

namespace smg::app {

struct EvaluateSettings {
  std::string method = "auto";           ///< "auto", "lattice", "tree" or "montecarlo"
  std::string nashconv = "auto";         ///< best responses: "auto", "tree", "markov" or "none"
  std::uint64_t node_limit = 1'000'000;  ///< largest path tree evaluated exactly
  /// Monte Carlo paths (when the tree is too large): 0 (default) chooses the count for `relative_error`, at
  /// most `max_samples`; a count ≥ 2 draws exactly that many.
  std::int64_t samples = 0;
  double relative_error = 1e-3;       ///< target of the chosen count: standard errors of U and of the mean value
  std::int64_t max_samples = 10'000;  ///< cap of the chosen count (≥ 256)
  std::uint64_t seed = 1;             ///< Monte Carlo seed

  /// Throws SettingsError naming the field.
  void validate() const;
  EvaluationOptions options() const;
};

struct EvaluateResult {
  ProfileEvaluation evaluation;
  std::optional<NashConvResult> nashconv;  ///< unless nashconv = "none"
  EvaluationOptions options;               ///< resolved
  std::optional<NashConvOptions> nashconv_options;
};

EvaluateResult evaluate(const StorageGame& game, const Policy& policy, const EvaluateSettings& settings = {});

}  // namespace smg::app
