#include "smg/results/price_files.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>

#include "smg/results/atomic_file.hpp"
#include "smg/results/demand_response_files.hpp"
#include "smg/results/json_writer.hpp"
#include "smg/results/solution_table.hpp"
#include "smg/results/storage_files.hpp"

namespace smg {
namespace {

std::string constraints_text(const app::PriceResult& result);

}  // namespace

namespace {

/// A searched price rule: α, β, γ1, γ2 (study, two-tier's lower tier), or a per-stage rule as its
/// [pricing] (rule, the lists α_t, β_t, γ1, γ2).
Json rule_json(const PricingRule& p) {
  if (p.family == PriceRuleFamily::PerStage) return pricing_rule_json(p);
  return Json{{"alpha", p.alpha}, {"beta", p.beta}, {"gamma1", p.gamma1}, {"gamma2", p.gamma2}};
}

/// E[D], E[P] and E[D] − e per stage game of a storage-game evaluation.
Json expected_stages_json(const Scenario& scenario, const ProfileEvaluation& e) {
  Json stages = Json::array();
  for (const StageExpectation& s : e.stages) {
    Json stage = stage_expectation_json(scenario.chain, s);
    stage["controllable"] = s.total_demand - s.e;
    stages.push_back(std::move(stage));
  }
  return stages;
}

void write_expected_stage_rows(std::ostream& out, const Scenario& scenario, const ProfileEvaluation& e) {
  out << fmt::format("{:>4} {:>8} {:>10} {:>8} {:>12} {:>10} {:>13}\n", "t", "omega", "e", "Pr(e)", "E[demand]",
                     "E[price]", "controllable");
  for (const StageExpectation& s : e.stages)
    if (s.probability > 0)
      out << fmt::format("{:>4} {:>8.6g} {:>10.8g} {:>8.4f} {:>12.8g} {:>10.6f} {:>13.8g}\n", s.t + 1,
                         scenario.chain.level(s.level), s.e, s.probability, s.total_demand, s.price,
                         s.total_demand - s.e);
}

/// The certificate of a point learned by cce: "certified": "CCE gap", the gap of its mixture
/// (mean and sum as NashConv is reported, the largest user's), its class and whether it is exact.
Json cce_gap_json(const CceGapPoint& gap) {
  const ReportedNashConv v = reported_nashconv(gap.sum_over_users, gap.mean_per_user);
  return Json{{"certified", kCceGapCertificate},
              {"cce_gap_mean", v.mean_per_user},
              {"cce_gap_sum", v.sum_over_users},
              {"cce_gap_max", gap.max_per_user},
              {"cce_gap_method", gap.method},
              {"certificate", gap.certificate}};
}

/// The storage game's U, its standard error (Monte Carlo) and NashConv of one equilibrium: the
/// checkpoints' (its class named), the history tree's where it fits, the bound where bounded.
Json equilibrium_json(const Scenario& scenario, const StorageEquilibrium& eq, const RelaxationBound* bound) {
  Json j = rule_json(eq.pricing);
  j["leader_payoff"] = eq.leader_payoff();
  j["leader_standard_error"] =
      eq.evaluation.leader_standard_error ? Json(*eq.evaluation.leader_standard_error) : Json(nullptr);
  j["exact"] = eq.evaluation.exact;
  j["evaluation"] = to_string(eq.evaluation.method);
  if (const CceGapPoint* gap = eq.cce_gap()) {
    j.merge_patch(cce_gap_json(*gap));
  } else {
    const NashConvPoint& nc = eq.learning.nashconv.back();
    const ReportedNashConv reported = reported_nashconv(nc.sum_over_users, nc.mean_per_user);
    j["nashconv_mean"] = reported.mean_per_user;
    j["nashconv_sum"] = reported.sum_over_users;
    j["nashconv_method"] = nc.method;
    j["certificate"] = nc.certificate;
  }
  if (eq.tree_certificate) {
    const NashConvResult& tree = *eq.tree_certificate;
    const ReportedNashConv t = reported_nashconv(tree.sum_over_users, tree.mean_per_user);
    j["tree_certificate"] = Json{{"nashconv_mean", t.mean_per_user},
                                 {"nashconv_sum", t.sum_over_users},
                                 {"nashconv_method", tree.method_name()},
                                 {"certificate", tree.certificate}};
  }
  if (bound) j["nashconv_bound"] = price_bound_json(*bound);
  if (eq.learning.cce_gap_bound) j["cce_gap_bound"] = nashconv_bound_json(*eq.learning.cce_gap_bound);  // as learn.json
  j["iterations"] = eq.learning.iterations;
  j["converged"] = eq.learning.converged;
  j["stages"] = expected_stages_json(scenario, eq.evaluation);
  return j;
}

std::string payoff_text(double u, const std::optional<double>& standard_error) {
  return standard_error ? fmt::format("{:.8g} ± {:.2g} (Monte Carlo)", u, *standard_error)
                        : fmt::format("{:.8g} (exact)", u);
}

/// One line: the bound on NashConv per user, with its standard error and confidence when sampled.
std::string bound_line(const RelaxationBound& b) {
  const ReportedNashConv v = reported_nashconv(b.sum_over_users, b.mean_per_user);
  if (b.exact)
    return fmt::format("{} bound <= {:.3g} per user ({}; a certificate)", b.bounds, v.mean_per_user, b.method_name());
  return fmt::format(
      "{} bound <= {:.3g} ± {:.2g} per user ({}); mean + 2·SE = {:.3g}, a statistical certificate at about "
      "{:.1f} %",
      b.bounds, v.mean_per_user, b.standard_error, b.method_name(), v.mean_per_user + 2 * b.standard_error,
      100 * kRelaxationConfidenceLevel);
}

std::string equilibrium_line(const StorageEquilibrium& eq) {
  if (const CceGapPoint* gap = eq.cce_gap())
    return fmt::format("CCE gap {:.3g} per user (largest {:.3g}; {}{}) of the learned mixture, {} regret-matching "
                       "iterations{}",
                       reported_nashconv(gap->sum_over_users, gap->mean_per_user).mean_per_user, gap->max_per_user,
                       gap->method, gap->certificate ? ", a certificate" : "", eq.learning.iterations,
                       eq.learning.converged ? "" : ", NOT at the tolerance");
  const NashConvPoint& nc = eq.learning.nashconv.back();
  std::string out = fmt::format("NashConv {:.3g} per user ({}), {} FP iterations{}",
                                reported_nashconv(nc.sum_over_users, nc.mean_per_user).mean_per_user, nc.method,
                                eq.learning.iterations, eq.learning.converged ? "" : ", NOT at the tolerance");
  if (eq.tree_certificate)
    out += fmt::format(
        "; certificate: NashConv {:.3g} per user ({})",
        reported_nashconv(eq.tree_certificate->sum_over_users, eq.tree_certificate->mean_per_user).mean_per_user,
        eq.tree_certificate->method_name());
  return out;
}

Json refinement_json(const Scenario& scenario, const app::PriceRefinement& r) {
  const RefinementResult& s = r.search;
  Json bounds = Json::object();
  for (const auto& [name, range] : {std::pair{"alpha", &r.options.alpha}, std::pair{"beta", &r.options.beta},
                                    std::pair{"gamma1", &r.options.gamma1}, std::pair{"gamma2", &r.options.gamma2}})
    if (*range) bounds[name] = Json::array({(*range)->low, (*range)->high});
  Json start = rule_json(s.start);
  start["leader_payoff"] = s.start_payoff;
  Json best;
  if (r.storage) {
    best = equilibrium_json(scenario, *r.storage, r.bound ? &*r.bound : nullptr);
  } else {
    best = rule_json(s.best);
    best["leader_payoff"] = s.best_payoff;
    if (r.demand) best["ne_gap"] = r.demand->ne_gap ? Json(*r.demand->ne_gap) : Json(nullptr);
  }
  Json trace = Json::array();
  for (const RefinementEvaluation& e : s.trace) {
    Json row = rule_json(e.pricing);
    row["leader_payoff"] = e.value.leader_payoff;
    row["admissible"] = e.value.admissible;
    if (e.value.nashconv) row["nashconv_mean"] = *e.value.nashconv;
    trace.push_back(std::move(row));
  }
  return Json{{"method", to_string(s.method)},
              {"bounds", std::move(bounds)},
              {"max_evaluations", r.options.max_evaluations},
              {"relative_tolerance", r.options.relative_tolerance},
              {"start", std::move(start)},
              {"best", std::move(best)},
              {"improved", s.improved},
              {"evaluations", s.evaluations},
              {"stop_reason", s.stop_reason},
              {"trace", std::move(trace)}};
}

std::string refinement_text(const app::PriceRefinement& r) {
  const RefinementResult& s = r.search;
  const PricingRule& p = s.best;
  std::string out =
      fmt::format("\nrefinement ({}, {} lower-level solves, {}): ", to_string(s.method), s.evaluations, s.stop_reason);
  if (!s.improved) return out + "no point better than the best grid point\n";
  if (p.family == PriceRuleFamily::PerStage)
    out += fmt::format("alpha_t = [{:.10g}],\n  beta_t = [{:.10g}], gamma1 = {:.10g}, gamma2 = {:.10g}\n",
                       fmt::join(p.stage_alpha, ", "), fmt::join(p.stage_beta, ", "), p.gamma1, p.gamma2);
  else
    out += fmt::format("alpha = {:.10g}, beta = {:.10g}, gamma1 = {:.10g}, gamma2 = {:.10g}\n", p.alpha, p.beta,
                       p.gamma1, p.gamma2);
  if (!r.storage)
    return out + fmt::format("  U = {:.8g} (+{:.3g} over the grid){}\n", s.best_payoff, s.best_payoff - s.start_payoff,
                             r.demand && r.demand->ne_gap ? fmt::format(", NE gap {:.3g}", *r.demand->ne_gap) : "");
  out += fmt::format("  U = {}, {}\n",
                     payoff_text(r.storage->leader_payoff(), r.storage->evaluation.leader_standard_error),
                     equilibrium_line(*r.storage));
  if (r.bound) out += fmt::format("  {}\n", bound_line(*r.bound));
  return out;
}

/// price.json on the storage game without its grid (the grid's points: storage_grid_point_json).
Json storage_price_head_json(const Scenario& scenario, const app::PriceResult& result, const Json& metadata) {
  const StoragePricingResult& r = *result.storage;
  Json doc;
  doc["metadata"] = metadata;  // the FP + MDP and evaluation options: metadata.options
  doc["scenario"] = scenario.name;
  doc["users"] = scenario.users_count();
  const bool cce = r.options.algorithm == StorageAlgorithm::NoRegret;
  doc["lower_level"] = cce ? "storage game, regret matching (the learned CCE)" : "storage game, FP + MDP";
  doc["gamma1"] = scenario.pricing.gamma1;
  doc["gamma2"] = scenario.pricing.gamma2;
  doc["iterations"] = r.iterations;
  doc["unconverged_points"] = r.unconverged();
  Json best = equilibrium_json(scenario, r.best, result.bound ? &*result.bound : nullptr);
  best["on_grid_edge"] = result.edge.names();
  doc["best"] = std::move(best);
  if (result.constraints.any()) doc["constraints"] = constraints_json(result);
  if (result.refinement) doc["refinement"] = refinement_json(scenario, *result.refinement);
  return doc;
}

/// One point of price.json's grid on the storage game.
Json storage_grid_point_json(const StoragePricingPoint& p) {
  Json point{{"alpha", p.alpha},
             {"beta", p.beta},
             {"leader_payoff", p.leader_payoff},
             {"leader_standard_error", p.leader_standard_error ? Json(*p.leader_standard_error) : Json(nullptr)},
             {"exact", p.exact}};
  if (p.cce_gap) {  // the certificate of a point learned by cce
    const ReportedNashConv v = reported_nashconv(p.cce_gap->sum_over_users, p.cce_gap->mean_per_user);
    point["cce_gap_mean"] = v.mean_per_user;
    point["cce_gap_sum"] = v.sum_over_users;
    point["cce_gap_max"] = p.cce_gap->max_per_user;
  } else {
    const ReportedNashConv nc = reported_nashconv(p.nashconv_sum, p.nashconv_mean);
    point["nashconv_mean"] = nc.mean_per_user;
    point["nashconv_sum"] = nc.sum_over_users;
  }
  point["iterations"] = p.iterations;
  point["converged"] = p.converged;
  if (p.feasible) point["feasible"] = *p.feasible;
  return point;
}

void write_storage_price_table(std::ostream& out, const Scenario& scenario, const app::PriceResult& result) {
  const StoragePricingResult& r = *result.storage;
  const FictitiousPlayOptions& fp = r.options.learning;
  const bool cce = r.options.algorithm == StorageAlgorithm::NoRegret;
  out << scenario_heading(scenario);
  if (cce)
    out << fmt::format(
        "leader payoff U over the pricing grid (gamma1 = {}, gamma2 = {}; lower level: storage game, the CCE learned "
        "by regret matching ({} averaging), each point to CCE gap <= {:g} per user or {} iterations, {} starts)\n\n",
        scenario.pricing.gamma1, scenario.pricing.gamma2, kCceAveragings.name(r.options.no_regret.averaging),
        fp.nashconv_tolerance.value_or(0), r.options.no_regret.iterations, r.options.warm_start ? "warm" : "cold");
  else
    out << fmt::format(
        "leader payoff U over the pricing grid (gamma1 = {}, gamma2 = {}; lower level: storage game, FP + MDP {}, "
        "each point to NashConv <= {:g} per user or {} iterations, {} starts)\n\n",
        scenario.pricing.gamma1, scenario.pricing.gamma2, to_string(fp.variant), fp.nashconv_tolerance.value_or(0),
        fp.iterations, r.options.warm_start ? "warm" : "cold");
  const std::size_t nb = result.grid.beta.size();
  out << fmt::format("{:>10}", "alpha\\beta");
  for (double b : result.grid.beta) out << fmt::format(" {:>14.8g}", b);
  for (std::size_t k = 0; k < r.grid.size(); ++k) {
    if (k % nb == 0) out << fmt::format("\n{:>10.6g}", r.grid[k].alpha);
    out << fmt::format(" {:>13.8g}{}", r.grid[k].leader_payoff, k == r.best_index ? "*" : " ");
  }
  std::int64_t most = 0;
  double worst = 0, largest_se = 0;
  for (const StoragePricingPoint& p : r.grid) {
    most = std::max(most, p.iterations);
    worst = std::max(worst, p.cce_gap ? p.cce_gap->mean_per_user : p.nashconv_mean);
    largest_se = std::max(largest_se, p.leader_standard_error.value_or(0));
  }
  out << fmt::format("\n\n{} {} iterations in all (at most {} at a point), largest {} {:.3g} per user; ", r.iterations,
                     cce ? "regret-matching" : "FP", most, cce ? "CCE gap" : "NashConv", worst);
  const std::size_t missed = r.unconverged();
  out << (missed == 0 ? "every point reached the tolerance\n"
                      : fmt::format("{} of {} points did NOT reach the tolerance\n", missed, r.grid.size()));
  if (largest_se > 0)
    out << fmt::format("U by Monte Carlo (the same random paths at every point), largest standard error {:.2g}\n",
                       largest_se);
  const StoragePricingPoint& best = r.best_point();
  out << fmt::format("\nbest: alpha = {}, beta = {}, U = {}\n  {}\n", best.alpha, best.beta,
                     payoff_text(best.leader_payoff, best.leader_standard_error), equilibrium_line(r.best));
  if (result.bound) out << fmt::format("  {}\n", bound_line(*result.bound));
  if (r.best.learning.cce_gap_bound) out << fmt::format("  {}\n", bound_line(*r.best.learning.cce_gap_bound));
  out << fmt::format("  evaluation: {}\n", evaluation_method_text(r.best.evaluation));
  out << grid_edge_warning(result.edge);
  if (result.constraints.any()) out << constraints_text(result);
  if (result.refinement) out << refinement_text(*result.refinement);
  const StorageEquilibrium& answer =
      result.refinement && result.refinement->search.improved ? *result.refinement->storage : r.best;
  out << fmt::format("\nexpected demand and price at the {} (reachable stage games):\n",
                     &answer == &r.best ? "best prices" : "refined prices");
  write_expected_stage_rows(out, scenario, answer.evaluation);
}

Json checks_json(const std::vector<ConstraintCheck>& checks) {
  Json out = Json::array();
  for (const ConstraintCheck& c : checks)
    out.push_back(Json{{"name", c.name}, {"value", c.value}, {"limit", c.limit}, {"holds", c.holds},
                       {"slack", c.slack}});
  return out;
}

/// The tariffs side by side: one column each, and against the flat tariff (the first) in per cent.
void write_comparison_text(std::ostream& out, const std::vector<app::TariffIndicators>& tariffs) {
  out << "\ntariffs compared (G2):\n";
  for (std::size_t k = 0; k < tariffs.size(); ++k)
    out << fmt::format("  [{}] {}: {}\n", k + 1, tariffs[k].tariff, tariffs[k].label);
  out << fmt::format("\n{:<34}", "");
  for (std::size_t k = 0; k < tariffs.size(); ++k)
    out << fmt::format(" {:>24}", fmt::format("[{}] {}", k + 1, tariffs[k].tariff));
  out << '\n';
  const auto row = [&](const std::string& name, auto number) {
    out << fmt::format("{:<34}", name);
    const std::optional<double> base = number(tariffs.front().indicators);
    for (std::size_t k = 0; k < tariffs.size(); ++k) {
      const std::optional<double> v = number(tariffs[k].indicators);
      std::string cell = v ? fmt::format("{:.6g}", *v) : "-";
      if (k > 0 && v && base && *base > 0)
        cell += fmt::format(" ({:+.1f}%)", 100 * (*v - *base) / *base);
      else if (k > 0 && v && base)
        cell += fmt::format(" ({:+.4g})", *v - *base);
      out << fmt::format(" {:>24}", cell);
    }
    out << '\n';
  };
  using I = DemandResponseIndicators;
  row("peak max_t E[D^t]", [](const I& r) { return std::optional(r.peak_demand); });
  row("peak-to-average ratio", [](const I& r) { return r.peak_to_average; });
  row("energy", [](const I& r) { return std::optional(r.energy); });
  row("revenue", [](const I& r) { return r.revenue; });
  row("leader payoff U", [](const I& r) { return r.leader_payoff; });
  row("users' value", [](const I& r) { return r.users_value; });
  for (std::size_t g = 0; g < tariffs.front().indicators.bills.size(); ++g)
    row(fmt::format("bill per user, {}", tariffs.front().indicators.bills[g].group), [g](const I& r) {
      return g < r.bills.size() ? std::optional(r.bills[g].per_user()) : std::nullopt;
    });
  out << "(in brackets: the change against [1], flat; in per cent where flat's value is positive)\n";
}

std::string checks_text(const std::vector<ConstraintCheck>& checks) {
  std::string out;
  for (const ConstraintCheck& c : checks)
    out += fmt::format("  {:<32} {:>14.8g}  limit {:>14.8g}  {}\n", c.name, c.value, c.limit,
                       c.holds ? "holds" : "BROKEN");
  return out;
}

/// Where the answer of either game stands against the constraints: each one at the best
/// feasible point, those that bind, and the best of all points when they do.
struct ConstraintsAnswer {
  const std::vector<ConstraintCheck>& at_best;
  const std::vector<std::string>& binding;
  std::optional<std::array<double, 3>> unconstrained_best;  ///< α, β (NaN for the per-stage rule's), U
};
ConstraintsAnswer constraints_answer(const app::PriceResult& result) {
  if (result.exact) {
    const ExactPricingResult& x = *result.exact;
    ConstraintsAnswer a{x.checks, x.binding, std::nullopt};
    if (x.unconstrained) {
      const bool per_stage = x.unconstrained->best.family == PriceRuleFamily::PerStage;
      const double nan = std::numeric_limits<double>::quiet_NaN();
      a.unconstrained_best = std::array{per_stage ? nan : x.unconstrained->best.alpha,
                                        per_stage ? nan : x.unconstrained->best.beta, x.unconstrained->leader_payoff};
    }
    return a;
  }
  if (result.storage) {
    const StoragePricingResult& r = *result.storage;
    ConstraintsAnswer a{r.best_point().checks, r.binding, std::nullopt};
    if (r.unconstrained_best_index) {
      const StoragePricingPoint& u = r.grid[*r.unconstrained_best_index];
      a.unconstrained_best = std::array{u.alpha, u.beta, u.leader_payoff};
    }
    return a;
  }
  const PricingSearchResult& r = result.search;
  ConstraintsAnswer a{r.best_checks, r.binding, std::nullopt};
  if (r.unconstrained_best_index) {
    const PricingGridPoint& u = r.grid[*r.unconstrained_best_index];
    a.unconstrained_best = std::array{u.alpha, u.beta, u.leader_payoff};
  }
  return a;
}

std::string constraints_text(const app::PriceResult& result) {
  const ConstraintsAnswer a = constraints_answer(result);
  std::string out = "\nconstraints at the best feasible point";
  if (result.bills_flat_price) out += fmt::format(" (bills against the flat tariff at {:.6g})", *result.bills_flat_price);
  out += ":\n" + checks_text(a.at_best);
  const char* best_of_all = result.exact ? "the optimum without them" : "the best of all points";
  if (a.binding.empty()) {
    out += fmt::format("none binds: {} satisfies them all\n", result.exact ? best_of_all : "the best point of the grid");
  } else {
    const auto& [alpha, beta, payoff] = *a.unconstrained_best;
    out += fmt::format("binding: {} ({}{}, U = {:.6f}, breaks {})\n", fmt::join(a.binding, ", "), best_of_all,
                       std::isnan(alpha) ? "" : fmt::format(", alpha = {}, beta = {}", alpha, beta), payoff,
                       a.binding.size() == 1 ? "it" : "them");
  }
  if (result.refinement) out += "constraints at the refined point:\n" + checks_text(result.refinement->checks);
  return out;
}

Json exact_price_json(const Scenario& scenario, const app::PriceResult& result, const Json& metadata) {
  const ExactPricingResult& x = *result.exact;
  const DemandGameSolution& sol = x.best_solution;
  Json doc;
  doc["metadata"] = metadata;
  doc["scenario"] = scenario.name;
  doc["users"] = scenario.users_count();
  doc["solver"] = sol.solver;
  doc["rule"] = kPriceRuleFamilies.name(scenario.pricing.family);
  doc["gamma1"] = scenario.pricing.gamma1;
  doc["gamma2"] = scenario.pricing.gamma2;
  Json e;
  e["box"] = Json{{"alpha", Json::array({x.options.alpha_low, x.options.alpha_high})},
                  {"beta", Json::array({x.options.beta_low, x.options.beta_high})}};
  e["tolerance"] = x.options.tolerance;
  e["max_boxes"] = x.options.max_boxes;
  e["tie_rule"] = x.tie_rule;
  e["supremum"] = x.supremum;
  e["leader_payoff"] = x.leader_payoff;
  e["attained"] = x.attained;
  e["converged"] = x.converged;
  e["boxes"] = x.boxes;
  Json best = rule_json(x.best);
  best["leader_payoff"] = x.leader_payoff;
  best["ne_gap"] = sol.ne_gap ? Json(*sol.ne_gap) : Json(nullptr);
  best["selection"] = sol.selection;
  best["stages"] = best_stages_json(sol.outcomes);
  e["best"] = std::move(best);
  Json problems = Json::array();
  for (const ExactStageOptimum& p : x.problems)
    problems.push_back(Json{{"stage", p.stage < 0 ? Json(nullptr) : Json(p.stage + 1)},
                            {"alpha", p.alpha},
                            {"beta", p.beta},
                            {"leader_payoff", p.leader_payoff},
                            {"upper_bound", p.upper_bound},
                            {"attained", p.attained},
                            {"converged", p.converged},
                            {"boxes", p.boxes}});
  e["problems"] = std::move(problems);
  doc["exact"] = std::move(e);
  return doc;
}

void write_exact_price_table(std::ostream& out, const Scenario& scenario, const app::PriceResult& result) {
  const ExactPricingResult& x = *result.exact;
  const bool per_stage = x.best.family == PriceRuleFamily::PerStage;
  out << scenario_heading(scenario);
  out << fmt::format(
      "exact optimum of the leader payoff U on the demand game (rule {}, gamma1 = {}, gamma2 = {}, lower level: {})\n",
      kPriceRuleFamilies.name(scenario.pricing.family), scenario.pricing.gamma1, scenario.pricing.gamma2,
      x.best_solution.solver);
  out << fmt::format("box: alpha in [{}, {}], beta in [{}, {}]{}; tolerance {:g} (relative); {} boxes{}\n",
                     x.options.alpha_low, x.options.alpha_high, x.options.beta_low, x.options.beta_high,
                     per_stage ? " for every stage" : "", x.options.tolerance, x.boxes,
                     per_stage ? fmt::format(" in {} problems", x.problems.size()) : "");
  out << fmt::format("tie rule: {}\n\n", x.tie_rule);
  out << fmt::format("supremum of U over the box: {:.10g} (certified upper bound)\n", x.supremum);
  if (per_stage) {
    out << "best point:\n";
    out << fmt::format("{:>6} {:>18} {:>18} {:>14} {:>9} {:>8}\n", "stage", "alpha", "beta", "U part", "attained",
                       "boxes");
    for (const ExactStageOptimum& p : x.problems)
      out << fmt::format("{:>6} {:>18.12g} {:>18.12g} {:>14.8g} {:>9} {:>8}\n", p.stage + 1, p.alpha, p.beta,
                         p.leader_payoff, p.attained ? "yes" : "no", p.boxes);
  } else {
    out << fmt::format("best point: alpha = {:.12g}, beta = {:.12g}\n", x.best.alpha, x.best.beta);
  }
  std::string how;
  if (x.attained)
    how = "attains the supremum";
  else if (x.converged)
    how = fmt::format("{:.3g} below the supremum, within the tolerance (not attained: approached at a region's open "
                      "boundary, the point lies inside the region)",
                      x.supremum - x.leader_payoff);
  else
    how = fmt::format("{:.3g} below the supremum, NOT within the tolerance: the box budget (exact_max_boxes) ran out",
                      x.supremum - x.leader_payoff);
  out << fmt::format("  U = {:.10g}{}, {}\n", x.leader_payoff,
                     x.best_solution.ne_gap ? fmt::format(" (NE gap {:.3g})", *x.best_solution.ne_gap) : "", how);
  out << "\nequilibrium at the best prices:\n";
  write_stage_rows(out, x.best_solution);
}

}  // namespace

// price.json's `nashconv_bound`: named by its class as the NashConv beside it (price_files.hpp).
Json price_bound_json(const RelaxationBound& b) {
  const ReportedNashConv v = reported_nashconv(b.sum_over_users, b.mean_per_user);
  Json j{{"kind", "information relaxation"},
         {"nashconv_mean", v.mean_per_user},
         {"nashconv_sum", v.sum_over_users},
         {"nashconv_method", b.method_name()},
         {"certificate", b.exact ? Json(true) : Json("statistical")},
         {"exact", b.exact},
         {"paths", b.paths}};
  if (!b.exact) j["seed"] = b.seed;
  j["penalty"] = b.penalty;
  j["standard_error"] = b.standard_error;
  j["confidence_bound"] = v.mean_per_user + 2 * b.standard_error;
  j["confidence_level"] = b.exact ? 1.0 : kRelaxationConfidenceLevel;
  return j;
}

/// The constraints as given, where the answer stands against each, and those that bind.
Json constraints_json(const app::PriceResult& result) {
  Json given = Json::object();
  for (const auto& [field, v] : result.constraints.given()) given[field] = v;
  const ConstraintsAnswer a = constraints_answer(result);
  Json doc{{"given", given}, {"at_best", checks_json(a.at_best)}, {"binding", a.binding}};
  if (result.bills_flat_price) doc["bills_flat_price"] = *result.bills_flat_price;
  if (a.unconstrained_best) {
    const auto& [alpha, beta, payoff] = *a.unconstrained_best;
    doc["unconstrained_best"] = std::isnan(alpha) ? Json{{"leader_payoff", payoff}}
                                                  : Json{{"alpha", alpha}, {"beta", beta}, {"leader_payoff", payoff}};
  }
  if (result.exact && result.exact->unconstrained)
    doc["unconstrained_supremum"] = result.exact->unconstrained->supremum;
  if (result.refinement) doc["at_refined"] = checks_json(result.refinement->checks);
  return doc;
}

namespace {

/// The keys of a small document, one by one (its order kept).
template <class Sink>
void describe_keys(Sink& sink, const Json& doc) {
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    sink.key(it.key());
    sink.value(it.value());
  }
}

/// price.json as calls on `sink` (results/json_writer.hpp): the grid point by point, the
/// best point's stages stage by stage; the small blocks whole.
template <class Sink>
void describe_price(Sink& sink, const Scenario& scenario, const app::PriceResult& result, const Json& metadata) {
  const std::string name = app::priced_scenario_name(scenario, result);
  if (result.storage) {
    Json head = storage_price_head_json(scenario, result, metadata);
    head["scenario"] = name;
    sink.begin_object();
    describe_keys(sink, head);
    sink.key("grid");
    sink.begin_array();
    for (const StoragePricingPoint& p : result.storage->grid) sink.value(storage_grid_point_json(p));
    sink.end_array();
    sink.end_object();
    return;
  }
  // Each block before the (long) grid, as on the storage game.
  const auto before_grid = [&](Sink& s) {
    if (!result.comparison.empty()) {
      s.key("comparison");
      s.begin_array();
      for (const app::TariffIndicators& t : result.comparison) write_indicators(s, t);
      s.end_array();
    }
    if (result.constraints.any()) {
      s.key("constraints");
      s.value(constraints_json(result));
    }
    if (result.refinement) {
      s.key("refinement");
      s.value(refinement_json(scenario, *result.refinement));
    }
  };
  if (result.exact) {  // no grid: the document is small but for the best point's stages
    Json doc = exact_price_json(scenario, result, metadata);
    doc["scenario"] = name;
    sink.begin_object();
    describe_keys(sink, doc);
    before_grid(sink);
    sink.end_object();
    return;
  }
  // Without a refinement, constraints or a comparison the G2 document is the grid search's (its
  // bytes are pinned: tests/reference/bundled_outputs.sha256).
  describe_pricing(sink, scenario, result.search, metadata, name, before_grid);
}

}  // namespace

Json price_json(const Scenario& scenario, const app::PriceResult& result, const Json& metadata) {
  JsonBuilder doc;
  describe_price(doc, scenario, result, metadata);
  return std::move(doc.result());
}

void write_price_json(std::ostream& out, const Scenario& scenario, const app::PriceResult& result,
                      const Json& metadata) {
  JsonWriter writer(out, 2);
  describe_price(writer, scenario, result, metadata);
}

void write_price_table(std::ostream& out, const Scenario& scenario, const app::PriceResult& result) {
  if (result.without_storage) out << "priced without the users' batteries (every bmax = 0)\n";
  if (result.storage) {
    write_storage_price_table(out, scenario, result);
    return;
  }
  if (result.exact)
    write_exact_price_table(out, scenario, result);
  else
    write_pricing_table(out, scenario, result.search);
  if (result.constraints.any()) out << constraints_text(result);
  if (result.refinement) out << refinement_text(*result.refinement);
  if (!result.comparison.empty()) write_comparison_text(out, result.comparison);
}

std::string price_table(const Scenario& scenario, const app::PriceResult& result) {
  std::ostringstream out;
  write_price_table(out, scenario, result);
  return std::move(out).str();
}

void write_price_files(const std::filesystem::path& target, const Scenario& scenario, const app::PriceResult& result,
                       const Json& metadata) {
  OutputDirectory out(target);
  const std::filesystem::path& dir = out.path();
  write_file_atomically(dir / "price.json", [&](std::ostream& out) {
    write_price_json(out, scenario, result, metadata);
    out << '\n';
  });
  if (result.exact) {  // no grid was solved
    out.commit();
    return;
  }
  if (!result.storage) {
    write_file_atomically(dir / "grid.csv", [&](std::ostream& out) {
      // With constraints a last column says whether the point satisfies them.
      const bool constrained = result.constraints.any();
      fmt::print(out, "alpha,beta,leader_payoff,ne_gap{}\n", constrained ? ",feasible" : "");
      for (const PricingGridPoint& p : result.search.grid)
        fmt::print(out, "{},{},{},{}{}\n", p.alpha, p.beta, p.leader_payoff,
                   p.ne_gap ? fmt::format("{}", *p.ne_gap) : "",
                   constrained ? fmt::format(",{}", p.feasible.value_or(true)) : "");
    });
    out.commit();
    return;
  }
  const StoragePricingResult& r = *result.storage;
  // With constraints a last column says whether the point satisfies them, as on G2.
  const char* feasible_header = result.constraints.any() ? ",feasible" : "";
  const auto feasible_cell = [&](const StoragePricingPoint& p) {
    return result.constraints.any() ? fmt::format(",{}", p.feasible.value_or(true)) : std::string();
  };
  write_file_atomically(dir / "grid.csv", [&](std::ostream& out) {
    if (r.options.algorithm == StorageAlgorithm::NoRegret) {  // the certificate is the CCE gap
      fmt::print(out,
                 "alpha,beta,leader_payoff,leader_standard_error,exact,cce_gap_mean,cce_gap_sum,cce_gap_max,"
                 "cce_gap_method,iterations,converged{}\n",
                 feasible_header);
      for (const StoragePricingPoint& p : r.grid) {
        const ReportedNashConv v = reported_nashconv(p.cce_gap->sum_over_users, p.cce_gap->mean_per_user);
        fmt::print(out, "{},{},{},{},{},{},{},{},{},{},{}{}\n", p.alpha, p.beta, p.leader_payoff,
                   p.leader_standard_error ? fmt::format("{}", *p.leader_standard_error) : "", p.exact,
                   v.mean_per_user, v.sum_over_users, p.cce_gap->max_per_user, p.cce_gap->method, p.iterations,
                   p.converged, feasible_cell(p));
      }
      return;
    }
    fmt::print(out,
               "alpha,beta,leader_payoff,leader_standard_error,exact,nashconv_mean,nashconv_sum,nashconv_method,"
               "iterations,converged{}\n",
               feasible_header);
    for (const StoragePricingPoint& p : r.grid) {
      const ReportedNashConv nc = reported_nashconv(p.nashconv_sum, p.nashconv_mean);
      fmt::print(out, "{},{},{},{},{},{},{},{},{},{}{}\n", p.alpha, p.beta, p.leader_payoff,
                 p.leader_standard_error ? fmt::format("{}", *p.leader_standard_error) : "", p.exact, nc.mean_per_user,
                 nc.sum_over_users, p.nashconv_method, p.iterations, p.converged, feasible_cell(p));
    }
  });
  const StorageEquilibrium& answer =
      result.refinement && result.refinement->search.improved ? *result.refinement->storage : r.best;
  const StorageGame game = storage_game_at(app::priced_scenario(scenario, result), answer.pricing);
  write_file_atomically(dir / "policy.json",
                        [&](std::ostream& out) { write_policy_json(out, game, answer.learning.policy, metadata); });
  out.commit();
}

}  // namespace smg
