#pragma once
// Battery physics and own generation of a user group (issue 10, docs/storage-game.md
// "Battery physics and own generation"). Units: the scenario's energy unit (that of d, c, b
// and e) and its stage. At stored energy b (a level 0..bmax), own generation g ≥ 0 and action
// (d, c), the net flow at the battery's terminal is f = d + g − c:
//   f > 0: charge x = min(f, x̄, (bmax − (1−λ)·b)/η_c); the rest s = f − x is own generation
//          curtailed, so the action is feasible only if s ≤ g (purchases are never wasted);
//   f < 0: discharge y = −f, feasible only if y ≤ ȳ and y/η_d ≤ (1−λ)·b;
//   β' = (1−λ)·b + η_c·x − y/η_d ∈ [0, bmax], the expected next stored energy; the next level
//   is ⌊β'⌋ or ⌊β'⌋ + 1 with the probabilities that keep E[b'] = β' (lottery rounding);
//   the reward loses τ·(x + y) + h·b (throughput and holding costs).
// The defaults (η_c = η_d = 1, λ = 0, no limits, no costs, no own generation) are the ideal
// storage of docs/model.md 2.4: b' = b + d − c exactly.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace smg {

class RenewableChain;

/// The largest demand, storage level, consumption and own generation in whole units (dmax,
/// bmax, cmax, b¹, ĝ): INT32_MAX / 4, so that d + b + ĝ and its likes, summed in 32 bits,
/// cannot overflow. Larger values are refused with this limit in the message.
inline constexpr std::int32_t kMaxUnits = std::numeric_limits<std::int32_t>::max() / 4;

/// What one action does to the battery (all in energy units of one stage).
struct StorageStep {
  double next = 0;       ///< β' = E[b'], the next stored energy before rounding
  double charge = 0;     ///< x, taken in at the terminal
  double discharge = 0;  ///< y, delivered at the terminal
  double curtailed = 0;  ///< s, own generation neither consumed nor stored
  double lost = 0;       ///< (1 − η_c)·x + (1/η_d − 1)·y + λ·b
  double cost = 0;       ///< τ·(x + y) + h·b, subtracted from the stage reward
};

/// The next storage level as a lottery: b' = low w.p. 1 − p_high, low + 1 w.p. p_high.
struct StorageTransition {
  std::int32_t low = 0;
  double p_high = 0;
};

struct StoragePhysics {
  static constexpr double kNoLimit = std::numeric_limits<double>::infinity();
  /// Flows and levels closer than this to a bound or an integer count as on it.
  static constexpr double kTolerance = 1e-9;

  double charge_efficiency = 1;            ///< η_c ∈ (0, 1]: stored energy rises by η_c per unit charged
  double discharge_efficiency = 1;         ///< η_d ∈ (0, 1]: falls by 1/η_d per unit delivered
  double standing_loss = 0;                ///< λ ∈ [0, 1): share of the stored energy lost per stage
  double charge_limit = kNoLimit;          ///< x̄ ≥ 0, energy units per stage (terminal side)
  double discharge_limit = kNoLimit;       ///< ȳ ≥ 0, energy units per stage (terminal side)
  double throughput_cost = 0;              ///< τ ≥ 0 per unit charged or discharged
  double holding_cost = 0;                 ///< h ≥ 0 per stored unit per stage (on b at the stage's start)
  std::optional<double> generation_share;  ///< κ ≥ 0: own generation g^t = κ·max(e^t, 0)
  std::vector<double> generation;          ///< or g^t per stage (T values ≥ 0)

  /// No key differs from the ideal storage of docs/model.md 2.4 (own generation aside).
  bool ideal_storage() const;
  bool has_generation() const { return generation_share.has_value() || !generation.empty(); }
  /// Everything at its default: the model of docs/model.md 2.4.
  bool is_default() const { return ideal_storage() && !has_generation(); }
  /// A battery of levels 0..bmax starting at `initial` can move energy between stages: bmax > 0, it
  /// can deliver (ȳ > 0) and it can take energy in (x̄ > 0) or starts with some (b¹ > 0). Own
  /// generation does not count: without a usable battery it is consumed or curtailed at once.
  bool can_store(std::int32_t bmax, std::int32_t initial) const;
  /// g at stage t (0-based) with renewable energy e. Stage games with e < 0 have probability 0
  /// (the chain refuses reachable ones); there g counts e as 0.
  double own_generation(int t, double e) const;

  /// The step of action (d, c) at level b, or nullopt if it is infeasible (c < 0 and d outside
  /// D are not checked here).
  std::optional<StorageStep> step(std::int32_t b, std::int32_t bmax, std::int32_t d, std::int32_t c, double g) const;
  /// β' rounded by lottery; exact integers (ideal storage) give p_high = 0.
  static StorageTransition round(double next, std::int32_t bmax);

  /// Throws smg::Error with key `group_key`.generation[t] or .generation_share if own
  /// generation in some stage game of `chain` exceeds kMaxUnits (issue 25.2: beyond 2^31 it
  /// wrapped around in the cmax ≥ dmax + bmax + ĝ check).
  void validate_generation(const std::string& group_key, const RenewableChain& chain) const;
  /// Throws smg::Error with keys `group_key`.charge_efficiency etc. `bmax` of the group: the
  /// storage keys need bmax > 0.
  void validate(const std::string& group_key, std::int32_t bmax) const;
  /// The generation list must have one value per stage (checked once T is known).
  void validate_stages(const std::string& group_key, int stages) const;

  bool operator==(const StoragePhysics&) const = default;
};

}  // namespace smg
