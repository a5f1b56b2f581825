#pragma once
// Monte Carlo evaluation (docs/model.md 4.6) where the path tree is too large: renewable paths are
// sampled from p¹ and q̂ (seeded); along each path every class's storage distribution and
// expected reward are computed exactly (once per class, weighted by its count in the totals), so only the path is
// random (a conditional, lower-variance estimator). Standard errors are those of the mean over paths.

#include "smg/storage_game/evaluation.hpp"

namespace smg {

/// `samples` ≥ 2 paths drawn with `seed`.
ProfileEvaluation evaluate_monte_carlo(const StorageGame& game, const Policy& policy, std::int64_t samples,
                                       std::uint64_t seed);

/// Draws a level from a distribution by one uniform number (inverse CDF).
int sample_level(const std::vector<double>& distribution, double u);

}  // namespace smg
