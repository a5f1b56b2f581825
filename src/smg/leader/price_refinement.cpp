#include "smg/leader/price_refinement.hpp"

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

struct Search {
  const PricingRule* start;
  std::vector<const RefinedParameterField*> free;
  const std::function<RefinementValue(const PricingRule&)>* objective;
  RefinementResult* result;
  nlopt::opt* opt;
  std::exception_ptr error;

  PricingRule rule(const double* x) const {
    PricingRule p = *start;
    for (std::size_t k = 0; k < free.size(); ++k) p.*(free[k]->member) = x[k];
    return p;
  }
};

double evaluate(unsigned /*n*/, const double* x, double* /*gradient*/, void* data) {
  auto& s = *static_cast<Search*>(data);
  try {
    const PricingRule p = s.rule(x);
    const RefinementValue v = (*s.objective)(p);
    RefinementResult& r = *s.result;
    r.trace.push_back({p, v});
    ++r.evaluations;
    if (v.admissible && v.leader_payoff > r.best_payoff) {
      r.best = p;
      r.best_payoff = v.leader_payoff;
      r.improved = true;
    }
    return v.leader_payoff;
  } catch (...) {
    s.error = std::current_exception();
    s.opt->force_stop();
    return 0;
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
    const double x = start.*(p.member);
    if (x < range->low || x > range->high)
      throw SettingsError(p.field, fmt::format("{}:{} does not contain the start {}", range->low, range->high, x));
    free += range->low < range->high ? 1 : 0;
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
  Search search{&start, {}, &objective, &r, nullptr, nullptr};
  std::vector<double> x, low, high, step;
  for (const RefinedParameterField& p : kRefinedParameters) {
    const std::optional<RefinedParameter>& range = options.*(p.range);
    if (!range || range->low == range->high) continue;
    search.free.push_back(&p);
    x.push_back(start.*(p.member));
    low.push_back(range->low);
    high.push_back(range->high);
    step.push_back(range->step > 0 ? range->step : (range->high - range->low) / 10);
  }
  nlopt::opt opt(algorithm_of(options.method), static_cast<unsigned>(x.size()));
  search.opt = &opt;
  opt.set_lower_bounds(low);
  opt.set_upper_bounds(high);
  opt.set_initial_step(step);
  opt.set_maxeval(static_cast<int>(std::min<std::int64_t>(options.max_evaluations, 1 << 30)));
  opt.set_xtol_rel(options.relative_tolerance);
  opt.set_max_objective(evaluate, &search);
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
