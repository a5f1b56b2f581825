#include "smg/leader/price_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include <nlopt.hpp>

#include "smg/util/error.hpp"

namespace smg {
namespace {

nlopt::algorithm algorithm_of(RefinementMethod method) {
  switch (method) {
    case RefinementMethod::Bobyqa:
      return nlopt::LN_BOBYQA;
    case RefinementMethod::Subplex:
      return nlopt::LN_SBPLX;
    case RefinementMethod::Cobyla:
      return nlopt::LN_COBYLA;
    default:
      return nlopt::LN_NELDERMEAD;
  }
}

std::string result_name(nlopt::result r) {
  switch (r) {
    case nlopt::STOPVAL_REACHED:
      return "stop value reached";
    case nlopt::FTOL_REACHED:
      return "U tolerance reached";
    case nlopt::XTOL_REACHED:
      return "parameter tolerance reached";
    case nlopt::MAXEVAL_REACHED:
      return "max evaluations reached";
    case nlopt::MAXTIME_REACHED:
      return "max time reached";
    default:
      return "converged";
  }
}

/// One searched number of a pricing rule: a scalar member (α, β, γ1, γ2) or one stage's entry
/// of a per-stage list (α_t, β_t).
struct FreeParameter {
  double PricingRule::*scalar = nullptr;
  std::vector<double> PricingRule::*list = nullptr;
  std::size_t stage = 0;

  double& of(PricingRule& p) const { return scalar ? p.*scalar : (p.*list)[stage]; }
  double of(const PricingRule& p) const { return scalar ? p.*scalar : (p.*list)[stage]; }
};

/// The per-stage list a refined parameter stands for in a per-stage start (α → α_t, β → β_t);
/// null for γ1, γ2, which stay shared.
std::vector<double> PricingRule::*stage_list(const RefinedParameterField& p) {
  if (p.member == &PricingRule::alpha) return &PricingRule::stage_alpha;
  if (p.member == &PricingRule::beta) return &PricingRule::stage_beta;
  return nullptr;
}

/// The numbers `p` stands for in `start`: itself, or every stage's entry of a per-stage rule.
std::vector<FreeParameter> parameters_of(const RefinedParameterField& p, const PricingRule& start) {
  std::vector<double> PricingRule::*list =
      start.family == PriceRuleFamily::PerStage ? stage_list(p) : nullptr;
  if (!list) return {{p.member, nullptr, 0}};
  std::vector<FreeParameter> out;
  for (std::size_t t = 0; t < (start.*list).size(); ++t) out.push_back({nullptr, list, t});
  return out;
}

struct Search {
  const PricingRule* start;
  std::vector<FreeParameter> free;
  const std::function<RefinementValue(const PricingRule&)>* objective;
  RefinementResult* result;
  nlopt::opt* opt;
  std::exception_ptr error;

  PricingRule rule(const double* x) const {
    PricingRule p = *start;
    for (std::size_t k = 0; k < free.size(); ++k) free[k].of(p) = x[k];
    return p;
  }

  /// The objective at x, one lower-level solve, recorded in the trace; COBYLA asks for U and
  /// the constraints at the same x in turn, so the last point's value is kept and reused.
  const RefinementValue& value_at(const double* x) {
    if (!result->trace.empty() && std::equal(x, x + free.size(), last_x.begin())) return result->trace.back().value;
    const PricingRule p = rule(x);
    RefinementValue v = (*objective)(p);
    RefinementResult& r = *result;
    r.trace.push_back({p, std::move(v)});
    ++r.evaluations;
    last_x.assign(x, x + free.size());
    const RefinementValue& added = r.trace.back().value;
    if (added.admissible && added.leader_payoff > r.best_payoff) {
      r.best = p;
      r.best_payoff = added.leader_payoff;
      r.improved = true;
    }
    return added;
  }

  std::vector<double> last_x;
};

double evaluate(unsigned /*n*/, const double* x, double* /*gradient*/, void* data) {
  auto& s = *static_cast<Search*>(data);
  try {
    return s.value_at(x).leader_payoff;
  } catch (...) {
    s.error = std::current_exception();
    s.opt->force_stop();
    return 0;
  }
}

/// COBYLA's constraints c_k(x) ≤ 0: the negated relative slacks.
void constraints(unsigned m, double* result, unsigned /*n*/, const double* x, double* /*gradient*/, void* data) {
  auto& s = *static_cast<Search*>(data);
  try {
    const std::vector<double>& slacks = s.value_at(x).slacks;
    if (slacks.size() != m)
      throw InternalError(fmt::format("the refinement's objective gave {} constraint slacks at one point and {} at "
                                      "the first",
                                      slacks.size(), m));
    for (unsigned k = 0; k < m; ++k) result[k] = -slacks[k];
  } catch (...) {
    s.error = std::current_exception();
    s.opt->force_stop();
    for (unsigned k = 0; k < m; ++k) result[k] = 0;
  }
}

}  // namespace

RefinementMethod parse_refinement_method(const std::string& name, const std::string& field) {
  return kRefinementMethods.parse(name, field);
}

std::string to_string(RefinementMethod method) { return std::string(kRefinementMethods.name(method)); }

void validate_refinement(const RefinementOptions& options, const PricingRule& start) {
  if (options.max_evaluations < 1)
    throw SettingsError("refine_max_evaluations",
                        fmt::format("value {} is not allowed, must be ≥ 1", options.max_evaluations));
  if (!(options.relative_tolerance > 0 && std::isfinite(options.relative_tolerance)))
    throw SettingsError("refine_tolerance", fmt::format("value {} is not allowed, must be a finite number > 0",
                                                        options.relative_tolerance));
  std::size_t free = 0;
  for (const RefinedParameterField& p : kRefinedParameters) {
    const std::optional<RefinedParameter>& range = options.*(p.range);
    if (!range) continue;
    if (!(std::isfinite(range->low) && std::isfinite(range->high) && range->low > 0))
      throw SettingsError(
          p.field, fmt::format("{}:{} is not allowed, the bounds must be finite and > 0", range->low, range->high));
    if (range->low > range->high)
      throw SettingsError(p.field,
                          fmt::format("{}:{} is inverted, write low:high with low ≤ high", range->low, range->high));
    if (!(range->step >= 0 && std::isfinite(range->step)))
      throw SettingsError(p.field, fmt::format("initial step {} is not allowed, must be ≥ 0", range->step));
    if (start.family == PriceRuleFamily::PerStage && !stage_list(p) &&
        !(start.*(p.member == &PricingRule::gamma1 ? &PricingRule::stage_gamma1 : &PricingRule::stage_gamma2)).empty())
      throw SettingsError(p.field, "is not allowed with a per-stage rule whose γ is given per stage; only a shared "
                                   "γ1, γ2 is refined");
    const std::vector<FreeParameter> numbers = parameters_of(p, start);
    for (const FreeParameter& n : numbers) {
      const double x = n.of(start);
      if (x < range->low || x > range->high)
        throw SettingsError(p.field, fmt::format("{}:{} does not contain the start {}", range->low, range->high, x));
    }
    free += range->low < range->high ? numbers.size() : 0;
  }
  if (options.method != RefinementMethod::None && free == 0)
    throw SettingsError("refine", "has nothing to search: give some parameter bounds with low < high");
  if (options.method == RefinementMethod::Bobyqa && free < 2)
    throw SettingsError("refine", "bobyqa needs at least two parameters with low < high; use nelder-mead or sbplx");
}

RefinementResult refine_pricing(const PricingRule& start, double start_payoff,
                                const std::function<RefinementValue(const PricingRule&)>& objective,
                                const RefinementOptions& options) {
  validate_refinement(options, start);
  RefinementResult r;
  r.method = options.method;
  r.start = r.best = start;
  r.start_payoff = r.best_payoff = start_payoff;
  if (options.method == RefinementMethod::None) {
    r.stop_reason = "no refinement";
    return r;
  }
  Search search{&start, {}, &objective, &r, nullptr, nullptr, {}};
  std::vector<double> x, low, high, step;
  for (const RefinedParameterField& p : kRefinedParameters) {
    const std::optional<RefinedParameter>& range = options.*(p.range);
    if (!range || range->low == range->high) continue;
    for (const FreeParameter& n : parameters_of(p, start)) {
      search.free.push_back(n);
      x.push_back(n.of(start));
      low.push_back(range->low);
      high.push_back(range->high);
      step.push_back(range->step > 0 ? range->step : (range->high - range->low) / 10);
    }
  }
  nlopt::opt opt(algorithm_of(options.method), static_cast<unsigned>(x.size()));
  search.opt = &opt;
  opt.set_lower_bounds(low);
  opt.set_upper_bounds(high);
  opt.set_initial_step(step);
  opt.set_maxeval(static_cast<int>(std::min<std::int64_t>(options.max_evaluations, 1 << 30)));
  opt.set_xtol_rel(options.relative_tolerance);
  opt.set_max_objective(evaluate, &search);
  if (options.method == RefinementMethod::Cobyla) {
    // The constraints' count is the start's: it is solved first (the trace's first row), outside
    // the handlers below, so that the objective's errors reach the caller.
    const std::size_t m = search.value_at(x.data()).slacks.size();
    if (m > 0) opt.add_inequality_mconstraint(constraints, &search, std::vector<double>(m, 0.0));
  }
  double value = 0;
  try {
    r.stop_reason = result_name(opt.optimize(x, value));
  } catch (const nlopt::forced_stop&) {
    if (search.error) std::rethrow_exception(search.error);
    r.stop_reason = "stopped";
  } catch (const nlopt::roundoff_limited&) {
    r.stop_reason = "roundoff limited";
  } catch (const std::invalid_argument& e) {
    throw InternalError(fmt::format("NLopt rejected the refinement's arguments: {}", e.what()));
  } catch (const std::runtime_error& e) {
    r.stop_reason = fmt::format("NLopt failure: {}", e.what());
  }
  if (search.error) std::rethrow_exception(search.error);
  return r;
}

}  // namespace smg
