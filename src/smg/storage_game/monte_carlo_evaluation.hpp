#pragma once
// Monte Carlo evaluation (docs/model.md 4.6) where the path tree is too large: renewable paths are
// sampled from p¹ and q̂ (seeded); along each path every class's storage distribution and
// expected reward are computed exactly (once per class, weighted by its count in the totals), so only the path is
// random (a conditional, lower-variance estimator). Standard errors are those of the mean over paths.
//
// Paths come in blocks of kMonteCarloBlock; block k draws from its own stream Rng(stream_seed(seed, k)) and
// blocks are summed in their order, so the result has the same bytes with any number of threads (blocks run
// in parallel). The number of paths is fixed, or chosen: batches of blocks until the standard errors of U
// and of the users' mean value are at most a relative target (MonteCarloSampling).

#include "smg/storage_game/evaluation.hpp"
#include "smg/util/random.hpp"

namespace smg {

inline constexpr std::int64_t kMonteCarloBlock = 64;
/// Paths per batch when the count is chosen: the least number drawn, and the step between the checks.
inline constexpr std::int64_t kMonteCarloBatch = 128;

/// Exactly `samples` ≥ 2 paths drawn with `seed`.
ProfileEvaluation evaluate_monte_carlo(const StorageGame& game, const Policy& policy, std::int64_t samples,
                                       std::uint64_t seed);

/// Paths as `options` says: `samples` > 0 exactly that many, 0 chosen for `relative_error` (at most
/// `max_samples`).
ProfileEvaluation evaluate_monte_carlo(const StorageGame& game, const Policy& policy, const EvaluationOptions& options);

/// Draws a level from a distribution by one uniform number (inverse CDF).
int sample_level(const std::vector<double>& distribution, double u);
/// A renewable path e¹..e^T of `chain` drawn as Monte Carlo evaluation draws it: sample_level of
/// p¹, then of each stage's transition row from the level before, one uniform of `rng` per stage.
/// Writes its T levels to `levels`; `row` is scratch (resized to L).
void sample_path(const RenewableChain& chain, Rng& rng, std::vector<double>& row, int* levels);

}  // namespace smg
