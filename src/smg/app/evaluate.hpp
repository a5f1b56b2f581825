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
  std::int64_t samples = 10'000;         ///< Monte Carlo paths (≥ 2)
  std::uint64_t seed = 1;                ///< Monte Carlo seed

  /// Throws SettingsError naming the field.
  void validate() const;
};

struct EvaluateResult {
  ProfileEvaluation evaluation;
  std::optional<NashConvResult> nashconv;  ///< unless nashconv = "none"
};

EvaluateResult evaluate(const StorageGame& game, const Policy& policy, const EvaluateSettings& settings = {});

}  // namespace smg::app
