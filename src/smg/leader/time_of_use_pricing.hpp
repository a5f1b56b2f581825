#pragma once
// The leader's best time-of-use tariff on the demand game G2, exactly (docs/model.md 4.7b): for
// given blocks of stages, the block prices p_1..p_B that maximise U. P does not depend on D, so
// every user answers alone (d_i = dmax_i if θ_i > p, else dmin_i) and a block's stage games
// depend on its own price only: U = Σ_b U_b(p_b), B one-dimensional problems. In block b every
// stage game's total demand is the same step function D(p), non-increasing, constant on
// [θ_(k+1), θ_(k)) between consecutive distinct θ values (θ_(1) > θ_(2) > … the users' unit
// values), and there U_b(p) = W_b·(p − C)·D + (terms of D alone), W_b = Σ_{s∈b} Pr_s, is linear
// and non-decreasing in p. So sup U_b over [0, θ_(1)] is the best of U_b(θ_(k)⁻) with D at
// [θ_(k+1), θ_(k)) and U_b(θ_(1)) with D = Σ dmin: one sort of the users, then O(K) per block
// (K ≤ n distinct θ). Above θ_(1) nobody buys more than dmin and U_b only grows with p·Σ dmin,
// so the box is [0, θ_(1)] (the price the top user stops buying at).

#include <string>
#include <vector>

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// The tie rule the time-of-use optimum assumes, in words (reported with the result).
inline constexpr const char* kTimeOfUseTieRule =
    "every user answers alone, strict: a user whose theta equals the block's price buys dmin, so a block's demand is "
    "constant on [theta_(k+1), theta_(k)) (closed below, open above) and its U is approached from below theta_(k)";

/// One block's optimum.
struct TimeOfUseBlockOptimum {
  TariffBlock block;          ///< its stages and the price reported (attaining, or within the gap of, the supremum)
  double supremum = 0;        ///< sup of U_b over [0, price_high]
  double leader_payoff = 0;   ///< U_b at block.price
  double breakpoint = 0;      ///< the price the supremum is approached at: θ_(k) from below, or block.price if attained
  double total_demand = 0;    ///< D at block.price (the same at every stage game of G2)
  bool attained = false;      ///< U_b(block.price) is the supremum (else it lies just below a breakpoint)
  std::int64_t breakpoints = 0;  ///< candidate intervals examined (distinct θ values, + the top point)
};

struct TimeOfUsePricingResult {
  PricingRule best;                       ///< the time-of-use rule at the block prices
  double price_high = 0;                  ///< the box [0, price_high]: the largest θ
  double supremum = 0;                    ///< sup of U over the box (Σ of the blocks')
  double leader_payoff = 0;               ///< U at `best` (re-solved with profiles)
  bool attained = false;                  ///< every block's price attains its supremum
  std::vector<TimeOfUseBlockOptimum> blocks;
  std::string tie_rule = kTimeOfUseTieRule;
  DemandGameSolution best_solution;       ///< `best` solved with profiles
  double seconds = 0;
};

/// The blocks "1-7,8-17,18-24" (1-based stages, inclusive; "5" is the block 5-5) on a horizon of
/// `stages`: in order, without gaps or overlaps, covering 1..stages. Throws SettingsError naming
/// `key` and the block on any other text.
std::vector<TariffBlock> parse_tariff_blocks(const std::string& text, int stages, const std::string& key);
/// "1-8,9-16,17-24": the blocks as text.
std::string tariff_blocks_text(const std::vector<TariffBlock>& blocks);
/// The default blocks: night, day and evening, the horizon cut in three (stage k·T/3 rounded
/// down ends block k; T = 24: 1-8, 9-16, 17-24); one block per stage when T < 3.
std::vector<TariffBlock> default_tariff_blocks(int stages);

/// The best time-of-use tariff with `blocks` (prices ignored) on G2 of `scenario`, whose users'
/// answers are solved with `lower` (profiles on for the answer). The reported price of a block
/// whose supremum is not attained lies below its breakpoint so that U there is within
/// 1e-9·max(1, |sup U|)/B of the block's supremum. Throws smg::Error if the scenario has no
/// leader costs or a user has a utility table; SettingsError (`key`) if the blocks do not cover
/// the scenario's stages.
TimeOfUsePricingResult search_time_of_use_pricing(const Scenario& scenario, const std::vector<TariffBlock>& blocks,
                                                  const DemandGameOptions& lower, const std::string& key);

}  // namespace smg
