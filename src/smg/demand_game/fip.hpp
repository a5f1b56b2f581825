#pragma once
// The source study's FIP best-response process for G2 (docs/model.md 4.1, Algorithm 1). From a
// seeded random pure profile, every iteration k computes for each user its best-response
// strategy over all stage games (t, e) and its value improvement
//   ΔV_i^k = Σ_{(t,e)} Pr(t, e) · [g_i(BR) − g_i(current)],
// and the single user with the largest ΔV (ties: lower index) switches to it. It stops
// when max ΔV ≤ tolerance. Stage games with zero reach probability carry no weight in
// ΔV; once ΔV is exhausted the user with the largest unweighted gain on those stages
// updates, so that they too end at a Nash equilibrium.

#include <cstdint>
#include <functional>
#include <vector>

#include "smg/model/population.hpp"
#include "smg/model/pricing_rule.hpp"

namespace smg {

struct FipOptions {
  /// Seed of the random initial pure profile. Default 1.
  std::uint64_t seed = 1;
  /// Stop when every ΔV_i (and every unweighted gain at zero-probability stages) is
  /// ≤ tolerance; a stage switches only where its gain exceeds it. Default 1e-9.
  double tolerance = 1e-9;
  /// K_max: the process stops unconverged after this many iterations. Default 10^6.
  std::int64_t max_iterations = 1'000'000;
  /// Keep ΔV_i^k of every user and iteration (n·K doubles), e.g. for `--out`'s
  /// fip_trace.csv. Default false: only max ΔV and the potentials are kept.
  bool record_delta_v = false;
  /// Called after every iteration with (iterations done, max ΔV of that iteration), e.g.
  /// for progress on a terminal; it must not change the process. Default: none.
  std::function<void(std::int64_t, double)> progress;
  /// The trace's memory budget: called with (iterations, fip_trace_bytes of them, with the record
  /// of seen profiles for best-response dynamics) before the
  /// trace grows to hold that many (FipTraceBudget: a first chunk, then doubling, up to K_max);
  /// it throws to refuse, e.g. require_memory naming the setting that chose K_max (app/solve.hpp).
  /// Default: none, and the run calls require_memory naming `max_iterations` itself.
  std::function<void(std::int64_t, long double)> trace_budget;
};

/// What FIP did, iteration by iteration (k = 0 .. iterations−1).
struct FipTrace {
  std::int64_t iterations = 0;
  bool converged = false;
  std::vector<std::int64_t> updated_user;  ///< per k; −1 on the last, converged iteration
  std::vector<double> max_delta_v;         ///< per k: max_i ΔV_i^k
  std::vector<double> delta_v;             ///< k·n + i (if recorded)
  std::vector<double> expected_potential;  ///< per k, before the update: Σ Pr(t,e)·φ_{t,e}
  std::vector<double> potential_sum;       ///< per k, before the update: Σ φ_{t,e} (all stage games)
  /// Best-response dynamics of a general game only (best_response_dynamics.hpp): per k, the NE gap of
  /// the profile before the update (its potentials are NaN: there is none). Empty for FIP.
  std::vector<double> ne_gap;
};

struct FipResult {
  std::vector<std::int32_t> demands;  ///< stage-major: s·n + i
  std::vector<double> totals;         ///< Σ_i d_i per stage game
  FipTrace trace;
};

/// Best-response dynamics of a general game (best_response_dynamics.hpp) keeps one entry per
/// iteration in its record of the profiles seen (to stop on a cycle), an unordered_map from the
/// profile's 64-bit hash to the iteration: a node (next pointer, key, value: 24 bytes, 32 from
/// malloc) and its bucket pointer (8 bytes, up to 16 after the table doubles), 48 bytes;
/// counted as 64 (best_response_dynamics_test.cpp measures the map's allocations).
inline constexpr long double kSeenProfileBytes = 64;

/// The memory FIP's trace takes for `iterations` iterations on `users` users: per iteration
/// the five per-iteration columns (updated user, max ΔV, the two potentials, the NE gap of
/// best-response dynamics) and, with record_delta_v, n values of ΔV, twice over for the
/// vectors' growth by doubling; with `seen_profiles` (best-response dynamics) also the record
/// of the profiles seen, kSeenProfileBytes per iteration.
long double fip_trace_bytes(std::size_t users, bool record_delta_v, std::int64_t iterations,
                            bool seen_profiles = false);

/// The trace grows in chunks: the first holds about kFipTraceFirstChunkBytes (at least one
/// iteration, at most K_max); each next one doubles what is held, up to K_max. Only the first
/// is estimated before a run; a run that converges early never asks for K_max's worth.
inline constexpr long double kFipTraceFirstChunkBytes = 16.0L * 1024 * 1024;
std::int64_t fip_trace_first_chunk(std::size_t users, const FipOptions& options, bool seen_profiles = false);

/// The budget of a trace while it grows (run_fip, run_best_response_dynamics): before the
/// iteration that would pass the iterations checked so far, the next chunk is checked
/// (options.trace_budget, else require_memory naming max_iterations), so that a refusal
/// comes before the memory is used, mid-run. With `seen_profiles` (best-response dynamics) each
/// chunk counts the record of the profiles seen too (fip_trace_bytes).
class FipTraceBudget {
 public:
  FipTraceBudget(std::size_t users, const FipOptions& options, bool seen_profiles = false)
      : users_(users), options_(options), seen_profiles_(seen_profiles) {}
  /// Call before recording iteration k (0-based).
  void before_iteration(std::int64_t k) {
    if (k >= checked_) grow();
  }
  std::int64_t checked() const { return checked_; }

 private:
  void grow();
  std::size_t users_;
  const FipOptions& options_;
  bool seen_profiles_;
  std::int64_t checked_ = 0;
};

/// Runs FIP on the stage games `stages` (a, b per stage game s) weighted by `weights`.
FipResult run_fip(const Population& users, const std::vector<StageCoefficients>& stages,
                  const std::vector<double>& weights, const FipOptions& options);

}  // namespace smg
