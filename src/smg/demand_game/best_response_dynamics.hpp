#pragma once
// Best-response dynamics for G2 as a general game (docs/model.md 3.3a, 4.1): the FIP process of
// fip.hpp for stage prices that need not be affine in D (TwoTierPrice), whose stage games are not
// exact potential games, so nothing guarantees it ends. From the same seeded random pure profile
// as FIP, every iteration computes each user's exact best response in every stage game (a scan of
// D_i against the others' fixed total, GeneralStageGame) and its weighted improvement ΔV_i; the
// user with the largest ΔV (ties: lower index) moves, in the stage games where its gain exceeds
// the tolerance; zero-probability stage games as in FIP. It stops
//   - converged, when every ΔV_i and unweighted zero-probability gain is ≤ tolerance;
//   - cycling, when a profile repeats (the process is deterministic, so it would repeat forever;
//     profiles are compared by a 64-bit hash);
//   - at the cap, after max_iterations iterations.
// Unconverged, it keeps the profile with the smallest NE gap seen (the last one on a tie).

#include <cstdint>
#include <vector>

#include "smg/demand_game/fip.hpp"
#include "smg/model/population.hpp"
#include "smg/model/two_tier_price.hpp"

namespace smg {

struct BestResponseDynamicsResult {
  std::vector<std::int32_t> demands;  ///< the kept profile, stage-major: s·n + i
  std::vector<double> totals;         ///< Σ_i d_i per stage game of the kept profile
  /// Per iteration as FIP's (potentials NaN: there is none) with trace.ne_gap, the NE gap of the
  /// profile each iteration started from.
  FipTrace trace;
  double ne_gap = 0;  ///< max over stage games of the kept profile's NE gap
  std::int64_t kept_iteration =
      0;                  ///< the kept profile is the one iteration k (1-based) started from; iterations + 1: the last
  bool kept_last = true;  ///< the kept profile is the last one
  std::int64_t cycle_length = 0;  ///< > 0: the process stopped because a profile repeated after this many moves
};

/// Runs best-response dynamics on the stage games `prices` weighted by `weights`; options as FIP's
/// (seed, tolerance, max_iterations the move cap, record_delta_v, progress).
BestResponseDynamicsResult run_best_response_dynamics(const Population& users, const std::vector<TwoTierPrice>& prices,
                                                      const std::vector<double>& weights, const FipOptions& options);

}  // namespace smg
