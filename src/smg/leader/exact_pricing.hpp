#pragma once
// The leader's exact optimum on the demand game G2 (docs/model.md 4.7a): a certified branch
// and bound over boxes of prices. With the potential maximiser's selection (strict tie rule:
// a unit worth exactly its threshold is not taken), each stage game's total D*_s is a step
// function non-increasing in α and β, and at fixed D the leader's stage term
//   reach_s·[(a·D + b)·D − C·(D − e) − ½k·(D − e − r0)²],  a = α/(n·e + γ1), b = β/(e + γ2),
// is linear and increasing in (α, β) for D ≥ 0. On a box [α1, α2] × [β1, β2], D*_s lies in
// [D*_s(α2, β2), D*_s(α1, β1)], so the stage term is at most its largest value over those
// integers at (α2, β2): the box's upper bound. If every range is one value the box is exact
// (U is linear increasing on it, its maximum at (α2, β2)). Lower bounds are U at evaluated
// corners. Boxes are split in two, the one with the highest bound first, until the bound is
// within the tolerance of the best point's U or the box budget is spent.
//
// The study rule's U is one such 2-D problem over every stage game; the per-stage rule's
// separates by stage (stage t's games depend on α_t, β_t only): T independent problems.
//
// Constraints (leader/tariff_constraints.hpp; docs/model.md 4.7a): revenue R = Σ_s reach_s·P_s·D_s,
// the price P_s at every reachable stage game and the peak max_t Σ_l reach·D are monotone in
// (α, β) and D as U is, so a box's ranges of D bound them too: a box that misses a limit even at
// its most favourable end is infeasible and dropped, and U ≤ revenue_max − Σ_s reach_s·min cost_s
// tightens a box's bound. On an exact box R and P_s are linear in (α, β) and the peak constant:
// the constrained optimum is a vertex of the box cut by the constraints' half-planes (a 2-D
// linear programme), each vertex solved again and checked. Only feasible points become the best
// point. Bills are not taken: a group's demand is not monotone in the prices (ties split by user).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/leader/tariff_constraints.hpp"
#include "smg/model/scenario.hpp"

namespace smg {

/// The selection and tie rule the exact search assumes, in words (reported with the result).
inline constexpr const char* kExactTieRule =
    "potential maximiser, strict: a unit worth exactly its threshold b + a·(D0 + m) is not taken, so a region of "
    "constant demand is closed below-left and open above-right in (alpha, beta)";

struct ExactPricingOptions {
  /// The box of prices: α ∈ [alpha_low, alpha_high], β ∈ [beta_low, beta_high], 0 < low ≤ high
  /// (low = high keeps the parameter fixed). Per-stage: the same box for every α_t, β_t.
  double alpha_low = 0, alpha_high = 0, beta_low = 0, beta_high = 0;
  /// Stop when upper bound − best U ≤ tolerance·max(1, |best U|) (> 0). Default 1e-9.
  double tolerance = 1e-9;
  /// Boxes explored at most per 2-D problem (≥ 1); when spent, the result says so
  /// (converged = false) with its bounds. Default 10^6.
  std::int64_t max_boxes = 1'000'000;
  /// Revenue bounds, price cap and peak cap (bill_increase_max is refused); with the per-stage
  /// rule only the price and peak caps, which hold stage by stage.
  TariffConstraints constraints;
};

/// The optimum of one 2-D problem (the study rule's, or stage t's of the per-stage rule).
struct ExactStageOptimum {
  int stage = -1;                 ///< 0-based stage (per-stage), -1 for the study rule's one problem
  double alpha = 0, beta = 0;     ///< the best point found
  double leader_payoff = 0;       ///< its part of U (the problem's stage games only)
  double upper_bound = 0;         ///< certified: the supremum over the box is ≤ this
  bool attained = false;          ///< the best point's U equals the upper bound (to rounding)
  bool converged = false;         ///< upper bound − U ≤ the tolerance (false: the box budget ran out)
  bool feasible = true;           ///< a point satisfying the constraints was found (always, without)
  std::int64_t boxes = 0;         ///< boxes explored
  std::int64_t corner_solves = 0; ///< totals-only solves of the problem's stage games
};

struct ExactPricingResult {
  ExactPricingOptions options;
  PricingRule best;                          ///< the rule at the best point (study or per-stage)
  double supremum = 0;                       ///< certified upper bound of U over the box (Σ of the problems')
  double leader_payoff = 0;                  ///< U at `best` (re-solved with profiles)
  bool attained = false;                     ///< every problem's best point attains its upper bound
  bool converged = false;                    ///< every problem closed its gap to the tolerance
  std::int64_t boxes = 0;                    ///< boxes explored in all
  std::vector<ExactStageOptimum> problems;   ///< one (study) or one per stage (per-stage)
  std::string tie_rule = kExactTieRule;
  DemandGameSolution best_solution;          ///< `best` solved with profiles: its NE gap
  /// With constraints: each one at `best`; the unconstrained optimum (the same search without
  /// them) and the constraints it breaks, those that bind.
  std::vector<ConstraintCheck> checks;
  struct Unconstrained {
    PricingRule best;
    double leader_payoff = 0, supremum = 0;
  };
  std::optional<Unconstrained> unconstrained;
  std::vector<std::string> binding;
  double seconds = 0;
};

/// Throws SettingsError naming `exact_alpha_bounds` / `exact_beta_bounds` (not finite, ≤ 0,
/// inverted), `exact_tolerance` (≤ 0 or not finite), `exact_max_boxes` (< 1), a constraint
/// (TariffConstraints::validate) or `bill_increase_max` (not taken).
void validate_exact_pricing(const ExactPricingOptions& options);

/// The exact search for the study rule (one problem over (α, β)) or the per-stage rule (one
/// per stage over (α_t, β_t)); γ1, γ2 stay the scenario's. Throws smg::Error if the scenario has
/// no leader costs, its rule is another family, or the lower level is not the potential maximiser,
/// and Error naming `constraints` when no point of the box satisfies them (with the nearest miss);
/// SettingsError on bad options (`revenue_min`/`revenue_max` with the per-stage rule).
ExactPricingResult search_exact_pricing(const Scenario& scenario, const DemandGameSolver& solver,
                                        const ExactPricingOptions& options);

}  // namespace smg
