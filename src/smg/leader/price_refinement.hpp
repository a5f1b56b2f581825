#pragma once
// Continuous refinement of the leader's best grid point (issue 8 §2): a derivative-free
// local search of NLopt (Nelder–Mead, BOBYQA or Subplex) maximises U over (α, β) and,
// optionally, (γ1, γ2) within bounds, starting from the grid's best point. U is the leader's
// payoff at the lower level's equilibrium, one lower-level solve per evaluation, given by the
// caller (demand game G2 or storage game G1). For G2, U is piecewise linear in (α, β) (each
// stage's total demand is a step function of the prices, and the price is linear in α and β
// at fixed demand), with jumps where a stage's total changes: a local search finds a local
// maximum near the start, not necessarily the global one.
//
// A per-stage start (rule = per-stage, e.g. PricingRule::as_per_stage of the grid's best study
// point) is refined in every stage's α_t and β_t: the α and β ranges bound each of them, 2T
// parameters in all (48 on an hourly day), γ1 and γ2 shared. For G2 with per-stage parameters U
// separates by stage (docs/model.md 4.7a), for G1 it does not (storage couples the stages).
//
// The result is never worse than the start: the best evaluated point, or the start itself.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "smg/model/pricing_rule.hpp"
#include "smg/util/enum_table.hpp"

namespace smg {

enum class RefinementMethod { None, NelderMead, Bobyqa, Subplex, Cobyla };
/// NLopt's LN_NELDERMEAD, LN_BOBYQA, LN_SBPLX and LN_COBYLA, by the names users give. COBYLA is
/// the constrained one: it is told each constraint's slack (RefinementValue::slacks); the others
/// only see U, and a point that breaks a constraint is evaluated but cannot be the result.
inline constexpr EnumTable<RefinementMethod, 5> kRefinementMethods{{{{RefinementMethod::None, "none"},
                                                                     {RefinementMethod::NelderMead, "nelder-mead"},
                                                                     {RefinementMethod::Bobyqa, "bobyqa"},
                                                                     {RefinementMethod::Subplex, "sbplx"},
                                                                     {RefinementMethod::Cobyla, "cobyla"}}}};

/// "none", "nelder-mead", "bobyqa", "sbplx", "cobyla"; throws SettingsError naming `field` otherwise.
RefinementMethod parse_refinement_method(const std::string& name, const std::string& field = "refine");
std::string to_string(RefinementMethod method);

/// The range a parameter is searched in, and the search's first step in it.
struct RefinedParameter {
  double low = 0, high = 0;  ///< 0 < low ≤ high; low = high keeps the parameter fixed
  double step = 0;           ///< initial step (> 0); 0: a tenth of high − low
};

struct RefinementOptions {
  RefinementMethod method = RefinementMethod::NelderMead;
  /// α and β are searched when set; γ1, γ2 likewise. A parameter without a range stays at the
  /// start's value.
  std::optional<RefinedParameter> alpha, beta, gamma1, gamma2;
  std::int64_t max_evaluations = 200;  ///< lower-level solves at most (≥ 1)
  double relative_tolerance = 1e-6;    ///< stop when a step changes every parameter by less (relative)
};

/// The searched parameters of a pricing rule, in the order α, β, γ1, γ2: the settings field of
/// its bounds (app::PriceSettings), the rule's member and its range in the options.
struct RefinedParameterField {
  const char* field;
  double PricingRule::*member;
  std::optional<RefinedParameter> RefinementOptions::*range;
};
inline constexpr RefinedParameterField kRefinedParameters[] = {
    {"refine_alpha_bounds", &PricingRule::alpha, &RefinementOptions::alpha},
    {"refine_beta_bounds", &PricingRule::beta, &RefinementOptions::beta},
    {"refine_gamma1_bounds", &PricingRule::gamma1, &RefinementOptions::gamma1},
    {"refine_gamma2_bounds", &PricingRule::gamma2, &RefinementOptions::gamma2},
};

/// What one evaluation of the objective gives: U and whether the point may be the result
/// (e.g. the lower level reached its tolerance there).
struct RefinementValue {
  double leader_payoff = 0;
  bool admissible = true;
  /// The lower level's NashConv at the point (mean per user), when it is learned (G1).
  std::optional<double> nashconv = std::nullopt;
  /// Each constraint's slack at the point relative to its limit, slack / max(1, |limit|) (≥ 0:
  /// it holds), the same constraints in the same order at every point; empty without constraints.
  std::vector<double> slacks = {};
};

struct RefinementEvaluation {
  PricingRule pricing;
  RefinementValue value;
};

struct RefinementResult {
  RefinementMethod method = RefinementMethod::NelderMead;
  PricingRule start;
  double start_payoff = 0;
  PricingRule best;        ///< the best admissible point evaluated, or the start
  double best_payoff = 0;  ///< ≥ start_payoff
  bool improved = false;   ///< best_payoff > start_payoff
  std::int64_t evaluations = 0;
  std::string stop_reason;                  ///< why NLopt stopped ("max evaluations", "x tolerance", …)
  std::vector<RefinementEvaluation> trace;  ///< every evaluation, in order
};

/// Throws SettingsError (fields "refine", "refine_alpha_bounds", …, "refine_max_evaluations")
/// on bad options: inverted or non-positive bounds, a start outside them, nothing to search.
void validate_refinement(const RefinementOptions& options, const PricingRule& start);

/// Maximises `objective` from `start` (whose U is `start_payoff`, e.g. the grid's best).
/// An exception of the objective stops the search and reaches the caller.
RefinementResult refine_pricing(const PricingRule& start, double start_payoff,
                                const std::function<RefinementValue(const PricingRule&)>& objective,
                                const RefinementOptions& options);

}  // namespace smg
