#include "smg/app/price.hpp"

#include <algorithm>
#include <cmath>

#include "smg/demand_game/lifting.hpp"
#include "smg/leader/bills.hpp"
#include "smg/leader/flat_tariff.hpp"
#include "smg/leader/leader_payoff.hpp"
#include "smg/leader/storage_flat_tariff.hpp"
#include "smg/leader/time_of_use_pricing.hpp"
#include "smg/util/error.hpp"

namespace smg::app {
namespace {

/// The γ, α, β bounds fields with the pricing parameter each bounds.
/// The settings' bounds of each refined parameter, in the order of kRefinedParameters (α, β, γ1, γ2).
constexpr const std::optional<std::array<double, 2>> PriceSettings::*kBoundsOf[] = {
    &PriceSettings::refine_alpha_bounds, &PriceSettings::refine_beta_bounds, &PriceSettings::refine_gamma1_bounds,
    &PriceSettings::refine_gamma2_bounds};
static_assert(std::size(kBoundsOf) == std::size(kRefinedParameters));

ProgressEvent best_event(const char* task, std::size_t done, std::size_t total, double best) {
  ProgressEvent e{task, static_cast<std::int64_t>(done), static_cast<std::int64_t>(total), best};
  e.value_name = "best U";
  return e;
}

bool demand_game_applies(const Scenario& scenario) {
  try {
    require_demand_game(scenario);
    return true;
  } catch (const Error&) {
    return false;
  }
}

/// The scenario without its batteries, or as it is when it has none.
Scenario without_storage_if_any(const Scenario& scenario) {
  return has_storage(scenario.users) ? without_storage(scenario) : scenario;
}

void phase(const ProgressCallback& progress, const std::string& what) {
  if (progress) progress({what, 0, 0, {}, true});
}

/// A searched rule's prices for progress lines: "α = …, β = …", or "per-stage α_t, β_t" (too many to list).
std::string prices_text(const PricingRule& rule) {
  if (rule.family == PriceRuleFamily::PerStage)
    return fmt::format("per-stage α_t, β_t of {} stages", rule.stage_alpha.size());
  return fmt::format("α = {:g}, β = {:g}", rule.alpha, rule.beta);
}

/// refine_pricing, with a progress event after every evaluation.
RefinementResult refine_with_progress(const PricingRule& start, double start_payoff,
                                      const std::function<RefinementValue(const PricingRule&)>& objective,
                                      const RefinementOptions& options, const ProgressCallback& progress) {
  phase(progress, fmt::format("refining the best grid point{} ({}, at most {} lower-level solves)",
                              start.family == PriceRuleFamily::PerStage
                                  ? fmt::format(" as a per-stage rule, α_t and β_t of {} stages", start.stage_alpha.size())
                                  : "",
                              to_string(options.method), options.max_evaluations));
  std::size_t done = 0;
  double best = start_payoff;
  const auto reporting = [&](const PricingRule& rule) {
    const RefinementValue v = objective(rule);
    ++done;
    if (v.admissible) best = std::max(best, v.leader_payoff);
    if (progress)
      progress(best_event("refinement evaluation", done, static_cast<std::size_t>(options.max_evaluations), best));
    return v;
  };
  return refine_pricing(start, start_payoff, reporting, options);
}

/// A refusal of the grid as a whole before its first point (its work or memory, key
/// pricing.grid or pricing.grid.alpha) rethrown as the flag when --alpha or --beta chose the
/// grid (bad usage, exit 2), else at the scenario's file (its [pricing.grid]). Call it inside a
/// catch block. It used to name pricing.grid, exit 1, without a file, for a grid of flags too.
[[noreturn]] void rethrow_grid_refusal(const Scenario& scenario, const PriceSettings& settings, const Error& e) {
  if (dynamic_cast<const SettingsError*>(&e) == nullptr && e.key().starts_with("pricing.grid")) {
    const char* field = e.key() == "pricing.grid.alpha"  ? (settings.alpha ? "alpha" : nullptr)
                        : e.key() == "pricing.grid.beta" ? (settings.beta ? "beta" : nullptr)
                        : settings.alpha                 ? "alpha"
                        : settings.beta                  ? "beta"
                                                         : nullptr;
    if (field) throw SettingsError(field, e.detail());
    rethrow_at_scenario_place(scenario, e);
  }
  throw;
}

/// Pricing against the demand game G2 (and its refinement).
void price_demand_game(const Scenario& scenario, const PriceSettings& settings, const RefinementOptions& refine,
                       const ProgressCallback& progress, PriceResult& result) {
  PricingSearchOptions options;
  options.lower = settings.lower.options(scenario);
  result.lower = options.lower;
  options.constraints = settings.constraints;
  const DemandGameSolver solver(scenario);
  if (settings.constraints.needs_profiles()) {
    // The flat tariff the bills are held against (as smg report's baseline).
    DemandGameOptions totals = options.lower;
    totals.profiles = totals.solver == DemandSolverKind::Fip;
    const double flat = scenario.baseline_flat_price
                            ? *scenario.baseline_flat_price
                            : revenue_neutral_flat_price(solver.solve(scenario.pricing, totals).outcomes);
    result.bills_flat_price = flat;
    options.flat_bills = group_bills(scenario.users, flat_tariff_response(scenario, flat), scenario.chain.stages());
  }
  if (progress)
    options.progress = [&progress](std::size_t done, std::size_t total, const PricingGridPoint& best) {
      progress(best_event("pricing grid point", done, total, best.leader_payoff));
    };
  try {
    result.search = search_pricing(scenario, solver, result.grid, options);
  } catch (const Error& e) {
    rethrow_grid_refusal(scenario, settings, e);
  }
  result.edge = best_on_grid_edge(result.search);
  if (refine.method == RefinementMethod::None) return;

  DemandGameOptions totals = options.lower;
  totals.profiles = totals.solver == DemandSolverKind::Fip || options.constraints.needs_profiles();
  const auto checks_at = [&](const DemandGameSolution& solution) {
    return check_constraints(
        options.constraints, solution.outcomes, scenario.chain.stages(),
        options.constraints.needs_profiles() ? group_bills(scenario.users, solution) : std::vector<GroupBill>{},
        options.flat_bills);
  };
  const auto objective = [&](const PricingRule& rule) {
    const DemandGameSolution solution = solver.solve(rule, totals);
    // With constraints an infeasible point is evaluated but cannot be the result.
    const std::vector<ConstraintCheck> checks = checks_at(solution);
    RefinementValue v{expected_leader_payoff(*scenario.leader, solution.outcomes), feasible(checks)};
    for (const ConstraintCheck& c : checks) v.slacks.push_back(c.relative_slack());
    return v;
  };
  PricingRule start = scenario.pricing;
  start.alpha = result.search.best().alpha;
  start.beta = result.search.best().beta;
  if (settings.refine_per_stage) start = start.as_per_stage(scenario.chain.stages());
  PriceRefinement r{
      refine, refine_with_progress(start, result.search.best().leader_payoff, objective, refine, progress), {}, {}};
  DemandGameOptions certify = options.lower;
  certify.profiles = true;
  r.demand = solver.solve(r.search.best, certify);
  r.demand->leader_payoff = leader_payoff(scenario.leader, *r.demand);
  r.checks = checks_at(*r.demand);
  result.refinement = std::move(r);
}

/// The history-tree NashConv of `eq`'s policy (a certificate) when its checkpoints' class is
/// not one (the Markov MDP) and the path tree has at most the node limit.
void certify(const Scenario& scenario, const StoragePricingOptions& options, const ProgressCallback& progress,
             StorageEquilibrium& eq) {
  if (eq.learning.nashconv.empty() || eq.learning.nashconv.back().certificate) return;
  const StorageGame game = storage_game_at(scenario, eq.pricing);
  NashConvOptions tree;
  tree.best_response = BestResponseClass::HistoryTree;
  tree.node_limit = options.learning.nashconv_options.node_limit;
  if (game.tree_nodes(tree.node_limit + 1) > tree.node_limit) return;
  phase(progress, fmt::format("certifying the answer ({}) by the history-tree NashConv", prices_text(eq.pricing)));
  eq.tree_certificate = nash_conv(game, eq.learning.policy, tree);
}

/// The answer's bound options (the storage game's resolved seed); unset when `bound` is none.
std::optional<RelaxationBoundOptions> answer_bound_options(const PriceSettings& settings, std::uint64_t seed) {
  if (settings.bound != kAutomaticBound) return relaxation_bound_options(settings, seed);
  PriceSettings s = settings;
  s.bound = kNashConvBounds.name(NashConvBound::InformationRelaxation);
  return relaxation_bound_options(s, seed);
}

/// Whether `eq` is bounded: always with bound = information-relaxation; with auto only when its
/// NashConv is no certificate (neither the checkpoints' class nor the history tree's).
bool is_bounded(const PriceSettings& settings, const StorageEquilibrium& eq) {
  if (eq.cce_gap()) return false;  // the CCE gap is its certificate (validate refuses the NashConv bound)
  if (settings.bound != kAutomaticBound) return true;
  const bool certified =
      eq.tree_certificate || (!eq.learning.nashconv.empty() && eq.learning.nashconv.back().certificate);
  return !certified;
}

/// The NashConv bound by information relaxation of `eq`'s policy (docs/model.md 4.8), as
/// `smg evaluate --bound information-relaxation` bounds it at `eq`'s prices.
RelaxationBound bound_equilibrium(const Scenario& scenario, const RelaxationBoundOptions& options,
                                  const ProgressCallback& progress, const StorageEquilibrium& eq) {
  const StorageGame game = storage_game_at(scenario, eq.pricing);
  const auto limit = static_cast<std::uint64_t>(options.samples);
  const std::uint64_t paths = renewable_paths(game, limit + 1);
  phase(progress, fmt::format("bounding NashConv of the answer ({}) by information relaxation over {} paths ({})",
                              prices_text(eq.pricing), std::min(paths, limit),
                              paths <= limit ? "every path, exact" : fmt::format("sampled, seed {}", options.seed)));
  return information_relaxation_bound(game, eq.learning.policy, options);
}

/// The answer's NashConv bound (PriceSettings::bound), after `certify`: the best grid point's
/// and, when the refinement improved on it, the refined point's.
void bound_answers(const Scenario& scenario, const PriceSettings& settings, const ProgressCallback& progress,
                   PriceResult& result) {
  const StoragePricingResult& r = *result.storage;
  const std::optional<RelaxationBoundOptions> options = answer_bound_options(settings, r.options.learning.seed);
  if (!options) return;
  if (is_bounded(settings, r.best)) {
    result.bound = bound_equilibrium(scenario, *options, progress, r.best);
    result.bound_options = options;
  }
  if (!result.refinement || !result.refinement->storage) return;
  PriceRefinement& refined = *result.refinement;
  if (!refined.search.improved) {
    refined.bound = result.bound;  // the refined answer is the best grid point's
  } else if (is_bounded(settings, *refined.storage)) {
    refined.bound = bound_equilibrium(scenario, *options, progress, *refined.storage);
    result.bound_options = options;
  }
}

/// Pricing against the storage game G1 by FP + MDP at every point (and its refinement).
void price_storage_game(const Scenario& scenario, const PriceSettings& settings, const RefinementOptions& refine,
                        const ProgressCallback& progress, PriceResult& result) {
  StoragePricingOptions options = settings.storage_options(scenario);
  if (options.no_regret.cce_gap_bound)  // every point's every iteration walked along the bound's paths
    require_bound_work(StorageGame(scenario), *options.no_regret.cce_gap_bound, options.no_regret.iterations + 1);
  const std::uint64_t limit = options.learning.nashconv_options.node_limit;
  if (options.learning.nashconv_options.best_response == BestResponseClass::HistoryTree &&
      StorageGame(scenario).tree_nodes(limit + 1) > limit)
    throw SettingsError("nashconv", fmt::format("tree: the path tree has more than `node_limit` = {} nodes; raise the "
                                                "limit or use `nashconv=markov`",
                                                limit));
  options.constraints = settings.constraints;
  if (settings.constraints.needs_profiles()) {
    // The flat tariff the bills are held against: the users' MDP best responses to p̄
    // (leader/storage_flat_tariff.hpp), whatever their utility, batteries and own generation.
    double flat = 0;
    if (scenario.baseline_flat_price) {
      flat = *scenario.baseline_flat_price;
    } else if (const Scenario bare = without_storage_if_any(scenario); demand_game_applies(bare)) {
      // Linear utility: the demand game's revenue-neutral p̄ at the scenario's prices without the batteries.
      DemandGameOptions totals = settings.lower.options(bare);
      totals.profiles = totals.solver == DemandSolverKind::Fip;
      flat = revenue_neutral_flat_price(DemandGameSolver(bare).solve(bare.pricing, totals).outcomes);
    } else {
      // G2 cannot take these users (utility tables): the storage game's equilibrium at the
      // scenario's prices, learned with the pricing's options (one FP + MDP solve).
      phase(progress, fmt::format("the flat tariff's revenue-neutral price: the storage game's equilibrium (algorithm "
                                  "{}) at the scenario's prices ({})",
                                  kStorageAlgorithms.name(options.algorithm), prices_text(scenario.pricing)));
      StoragePricingOptions free = options;
      free.constraints = {};
      flat = revenue_neutral_flat_price(solve_storage_equilibrium(scenario, scenario.pricing, free).evaluation);
    }
    result.bills_flat_price = flat;
    const StorageFlatTariff response = storage_flat_tariff_response(scenario, flat);
    options.flat_bills = group_bills(scenario.users, response.class_of, response.evaluation.bills);
  }
  const bool cce = options.algorithm == StorageAlgorithm::NoRegret;
  phase(progress, fmt::format("{} on the storage game at {} grid points, each to {} <= {:g} or {} "
                              "iterations ({} starts)",
                              cce ? "regret matching (cce)" : "FP + MDP",
                              result.grid.alpha.size() * result.grid.beta.size(), cce ? "CCE gap" : "NashConv",
                              settings.nashconv_tolerance, options.learning.iterations,
                              options.warm_start ? "warm" : "cold"));
  StoragePricingProgress report;
  if (progress)
    report = [&progress](std::size_t done, std::size_t total, const StoragePricingPoint& best) {
      progress(best_event("pricing grid point", done, total, best.leader_payoff));
    };
  try {
    result.storage = search_storage_pricing(scenario, result.grid, options, report, settings.journal);
  } catch (const Error& e) {
    rethrow_grid_refusal(scenario, settings, e);
  }
  result.edge = grid_edge(result.storage->grid, result.storage->best_index);
  certify(scenario, options, progress, result.storage->best);
  if (refine.method == RefinementMethod::None) return;

  // Every evaluation starts from the best grid point's equilibrium, so that U is a function
  // of the prices alone; a point that misses the tolerance cannot be the result.
  const StorageEquilibrium& from = result.storage->best;
  const PricingRule start =
      settings.refine_per_stage ? from.pricing.as_per_stage(scenario.chain.stages()) : from.pricing;
  double best_payoff = result.storage->best_point().leader_payoff;
  std::optional<StorageEquilibrium> best;
  const auto objective = [&](const PricingRule& rule) {
    StorageEquilibrium eq = solve_storage_equilibrium(scenario, rule, options, &from.learning);
    // With constraints an infeasible point is evaluated but cannot be the result.
    RefinementValue v{eq.leader_payoff(), eq.learning.converged && feasible(eq.checks),
                      reported_nashconv(eq.learning.nashconv.back().sum_over_users, eq.nashconv()).mean_per_user};
    for (const ConstraintCheck& c : eq.checks) v.slacks.push_back(c.relative_slack());
    if (v.admissible && v.leader_payoff > best_payoff) {
      best_payoff = v.leader_payoff;
      best = std::move(eq);
    }
    return v;
  };
  PriceRefinement r{
      refine,
      refine_with_progress(start, result.storage->best_point().leader_payoff, objective, refine, progress),
      {},
      {}};
  if (r.search.improved) {
    r.storage = std::move(*best);
    certify(scenario, options, progress, *r.storage);
  } else {
    r.storage = from;
    r.storage->pricing = start;  // the same prices, in the refined family (per-stage: α_t = α, β_t = β)
  }
  r.checks = r.storage->checks;
  result.refinement = std::move(r);
}

/// The exact optimum on G2 (search = exact): no grid points are solved.
void price_exactly(const Scenario& scenario, const PriceSettings& settings, const ProgressCallback& progress,
                   PriceResult& result) {
  const std::string where = scenario_place(scenario, "");
  try {
    smg::require_demand_game(scenario.users, scenario.chain);
  } catch (const Error& e) {  // the group's check at the line of its [[users]] table
    throw Error(fmt::format("{}search = exact applies to the demand game G2 only, and here it does not: {}; use "
                            "search = grid (the storage game by FP + MDP at every point)",
                            scenario_place(scenario, e.key()), e.what()));
  }
  if (!scenario.pricing.affine())
    throw Error(fmt::format("{}pricing.rule: is \"{}\"; search = exact needs a price affine in demand (the "
                            "potential maximiser's step totals, docs/model.md 4.7a); use search = grid",
                            where, kPriceRuleFamilies.name(scenario.pricing.family)));
  result.lower = settings.lower.options(scenario);
  if (result.lower.solver == DemandSolverKind::Fip) {
    const std::string why =
        "fip is not allowed with search = exact: the exact optimum assumes the potential maximiser's selection "
        "(docs/model.md 3.7, 4.7a); use solver = potential or search = grid";
    if (settings.lower.solver) throw SettingsError("solver", why);
    throw Error(fmt::format("{}solver.method: {}", where, why));  // the scenario's [solver] chose fip
  }
  result.lower.profiles = true;
  ExactPricingOptions options = settings.exact_options(scenario);
  options.constraints = settings.constraints;
  validate_exact_pricing(options);
  phase(progress, fmt::format("exact optimum over alpha in [{:g}, {:g}], beta in [{:g}, {:g}] (branch and bound, "
                              "tolerance {:g}, at most {} boxes per problem)",
                              options.alpha_low, options.alpha_high, options.beta_low, options.beta_high,
                              options.tolerance, options.max_boxes));
  const DemandGameSolver solver(scenario);
  result.exact = search_exact_pricing(scenario, solver, options);
  result.search.solver = result.exact->best_solution.solver;
  result.search.seconds = result.exact->seconds;
}

/// Prices a flag chose (the grid's --alpha and --beta, the exact box's and the refinement's
/// bounds), at their largest, within the range smg computes payoffs in: refused before any
/// solving as bad usage naming the flag. The scenario's own prices and [pricing.grid] are
/// checked when it is read (Scenario::validate); a flag's price used to be refused only when
/// first solved, mid-search, as the scenario key it overrides (pricing.alpha, exit 1).
void require_flag_prices_in_range(const Scenario& scenario, const PriceSettings& settings) {
  if (!scenario.pricing.searchable()) return;
  const PricingGrid grid = settings.grid(scenario);
  const double grid_alpha = *std::max_element(grid.alpha.begin(), grid.alpha.end());
  const double grid_beta = *std::max_element(grid.beta.begin(), grid.beta.end());
  struct Corner {
    const char* alpha_field;  // the flag that chose α, nullptr if none did
    const char* beta_field;
    double alpha, beta;
  };
  std::vector<Corner> corners{
      {settings.alpha ? "alpha" : nullptr, settings.beta ? "beta" : nullptr, grid_alpha, grid_beta}};
  if (kPriceSearches.parse(settings.search, "search") == PriceSearch::Exact) {
    const ExactPricingOptions box = settings.exact_options(scenario);
    corners.push_back({settings.exact_alpha_bounds ? "exact_alpha_bounds" : corners[0].alpha_field,
                       settings.exact_beta_bounds ? "exact_beta_bounds" : corners[0].beta_field, box.alpha_high,
                       box.beta_high});
  }
  const auto& a = settings.refine_alpha_bounds;
  const auto& b = settings.refine_beta_bounds;
  if (a || b)
    corners.push_back({a ? "refine_alpha_bounds" : corners[0].alpha_field,
                       b ? "refine_beta_bounds" : corners[0].beta_field, a ? std::max((*a)[1], grid_alpha) : grid_alpha,
                       b ? std::max((*b)[1], grid_beta) : grid_beta});
  for (const Corner& c : corners) {
    if (!c.alpha_field && !c.beta_field) continue;  // the scenario's own prices
    PricingRule top = scenario.pricing;
    top.alpha = c.alpha;
    top.beta = c.beta;
    try {
      validate_payoff_range(scenario, top);
    } catch (const Error& e) {
      const bool alpha = e.key().ends_with(".alpha"), beta = e.key().ends_with(".beta");
      if (!alpha && !beta) throw;  // not the prices: the scenario's own (leader costs), as read
      const char* field = (alpha && c.alpha_field) || !c.beta_field ? c.alpha_field : c.beta_field;
      throw SettingsError(field, fmt::format("{}, or give a smaller `{}`", e.detail(), field));
    }
  }
}

}  // namespace

LearnSettings pricing_learn_settings() {
  LearnSettings s;
  s.variant = "expected";
  s.averaging = "reach-weighted";
  s.iterations = 20'000;
  s.policy_step_exponent = s.belief_step_exponent = 0.9;
  s.checkpoint_every = 10;
  return s;
}

const OptionTable<PriceSettings>& price_options() {
  static const OptionTable<PriceSettings> table = [] {
    OptionTable<PriceSettings> t;
    t.nest(lower_level_options(), SMG_OPTION(lower));
    // The storage game's FP + MDP at every grid point; `seed` above is also its seed.
    t.nest(learn_options(), SMG_OPTION(learn), {"seed", "bound", "bound_samples", "bound_penalty", "cce_band"});
    t.add("nashconv_tolerance", SMG_OPTION(nashconv_tolerance),
          "Storage game: each point stops at its certificate (mean per user) ≤ this: NashConv, or the CCE gap with "
          "cce",
          NumberRule::above(0))
        .add("warm_start", SMG_OPTION(warm_start),
             "Storage game: start each point from its neighbour's policy and beliefs (true) or from the uniform "
             "play (false)",
             {}, {}, "true with fp and omd, false with cce")
        .add("warm_step_offset", SMG_OPTION(warm_step_offset),
             "Storage game: a warm-started point's FP steps as if this many iterations had been run",
             NumberRule::at_least(0));
    // The answer's NashConv bound (storage game), with smg evaluate's rows and an automatic choice.
    add_bound_options(t,
                      "the bound when the answer's NashConv is no certificate: the path tree above the node limit "
                      "and the Markov MDP approximate");
    t.add("refine", SMG_OPTION(refine), "Refine the best grid point continuously (NLopt)", {},
          choices_of(kRefinementMethods,
                     {"no refinement", "LN_NELDERMEAD", "LN_BOBYQA", "LN_SBPLX", "LN_COBYLA, told the constraints"}))
        .add("refine_max_evaluations", SMG_OPTION(refine_max_evaluations), "Refinement: lower-level solves at most",
             NumberRule::at_least(1))
        .add("refine_per_stage", SMG_OPTION(refine_per_stage),
             "Refinement: search every stage's α_t and β_t (the per-stage rule, 2T parameters) from the best grid "
             "point")
        .add("search", SMG_OPTION(search), "How to search the prices (docs/model.md 4.7a)", {},
             choices_of(kPriceSearches, {"every grid point", "the exact optimum over a box on G2, by branch and bound"}))
        .add("exact_tolerance", SMG_OPTION(exact_tolerance),
             "search = exact: stop when the upper bound is within this of the best U, relative to max(1, |U|)",
             NumberRule::above(0))
        .add("exact_max_boxes", SMG_OPTION(exact_max_boxes),
             "search = exact: boxes explored at most per two-parameter problem", NumberRule::at_least(1))
        .add("compare_blocks", SMG_OPTION(compare_blocks),
             "compare: the blocks of the best time-of-use tariff, FIRST-LAST stages (1-based) in order covering "
             "every stage once, e.g. \"1-7,8-17,18-24\"",
             {}, {},
             "the scenario's blocks when its rule is time-of-use, else the horizon cut in three (T = 24: "
             "1-8,9-16,17-24)")
        .add("revenue_min", SMG_OPTION(constraints.revenue_min),
             "Constraint: the aggregator's expected revenue at least this (money)", {}, {}, "no bound")
        .add("revenue_max", SMG_OPTION(constraints.revenue_max),
             "Constraint: the aggregator's expected revenue at most this (money)", {}, {}, "no bound")
        .add("bill_increase_max", SMG_OPTION(constraints.bill_increase_max),
             "Constraint: every [[users]] group's bill at most this fraction above its bill under the flat "
             "tariff (0.05: 5 %)",
             NumberRule::at_least(0), {}, "no bound")
        .add("price_cap", SMG_OPTION(constraints.price_cap),
             "Constraint: the price of every reachable stage game at most this (money per energy)",
             NumberRule::above(0), {}, "no cap")
        .add("peak_cap", SMG_OPTION(constraints.peak_cap),
             "Constraint: the peak of expected demand max_t E[D^t] at most this (energy)", NumberRule::above(0),
             {}, "no cap");
    return t;
  }();
  return table;
}

void PriceSettings::validate() const {
  for (const auto& [field, values] : {std::pair{"alpha", &alpha}, std::pair{"beta", &beta}}) {
    if (!*values) continue;
    if ((*values)->empty()) throw SettingsError(field, "is empty; give at least one value");
    for (double v : **values)
      if (!(std::isfinite(v) && v > 0))
        throw SettingsError(field, fmt::format("value {} is not allowed, prices need alpha, beta > 0", v));
  }
  lower.validate();
  learn.validate();
  const bool cce = learn.algorithm == kStorageAlgorithms.name(StorageAlgorithm::NoRegret);
  if (cce && parse_refinement_method(refine, "refine") != RefinementMethod::None)
    throw SettingsError("refine",
                        fmt::format("{} is not allowed with algorithm = cce: the refinement compares NashConv at its "
                                    "points; use refine = none (the grid's best point against the learned CCE) or "
                                    "algorithm = fp",
                                    refine));
  if (cce && bound == kNashConvBounds.name(NashConvBound::InformationRelaxation) &&
      kRelaxationPenalties.parse(bound_penalty, "bound_penalty") != RelaxationPenalty::None)
    throw SettingsError("bound_penalty",
                        fmt::format("{} is not allowed with algorithm = cce and bound = information-relaxation: the "
                                    "CCE gap's bound walks the learned mixture, and the Markov penalty is built for "
                                    "one policy only; use bound_penalty = none",
                                    bound_penalty));
  if (learn.nashconv == "none")
    throw SettingsError("nashconv", fmt::format("none is not allowed here: each grid point stops at a {} tolerance",
                                                cce ? "CCE gap" : "NashConv"));
  if (!std::isfinite(nashconv_tolerance))
    throw SettingsError("nashconv_tolerance",
                        fmt::format("value {} is not allowed, must be a finite number > 0", nashconv_tolerance));
  price_options().validate(*this);
  constraints.validate();
  const RefinementMethod method = parse_refinement_method(refine, "refine");
  const PriceSearch how = kPriceSearches.parse(search, "search");
  if (how == PriceSearch::Exact) {
    if (lower.solver && parse_solver_kind(*lower.solver) == DemandSolverKind::Fip)
      throw SettingsError("solver",
                          "fip is not allowed with search = exact: the exact optimum assumes the potential maximiser's "
                          "selection (docs/model.md 3.7, 4.7a); use solver = potential or search = grid");
    if (method != RefinementMethod::None)
      throw SettingsError("refine",
                          fmt::format("{} is not allowed with search = exact: the exact search already returns the "
                                      "global optimum over its box; use refine = none or search = grid",
                                      refine));
    for (const auto& [field, bounds] :
         {std::pair{"exact_alpha_bounds", &exact_alpha_bounds}, std::pair{"exact_beta_bounds", &exact_beta_bounds}}) {
      if (!*bounds) continue;
      const auto [low, high] = **bounds;
      if (!(std::isfinite(low) && std::isfinite(high) && low > 0 && high > 0))
        throw SettingsError(field, fmt::format("{}:{} is not allowed; bounds must be finite and > 0", low, high));
      if (low > high)
        throw SettingsError(field,
                            fmt::format("{}:{} is inverted (low > high); give low:high with low <= high", low, high));
    }
  } else {
    for (const auto& [field, bounds] :
         {std::pair{"exact_alpha_bounds", &exact_alpha_bounds}, std::pair{"exact_beta_bounds", &exact_beta_bounds}})
      if (*bounds) throw SettingsError(field, "needs search = exact");
  }
  if (compare_blocks && !compare) throw SettingsError("compare_blocks", "needs compare (--compare)");
  if (refine_per_stage && method == RefinementMethod::None)
    throw SettingsError("refine_per_stage",
                        "needs a refinement method: give `refine` (nelder-mead, bobyqa, sbplx or cobyla)");
  RefinementOptions options;
  options.method = RefinementMethod::None;  // what a start needs is checked on the scenario
  options.max_evaluations = refine_max_evaluations;
  PricingRule start;
  for (std::size_t k = 0; k < std::size(kRefinedParameters); ++k) {
    const std::optional<std::array<double, 2>>& bounds = this->*kBoundsOf[k];
    if (!bounds) continue;
    if (method == RefinementMethod::None)
      throw SettingsError(kRefinedParameters[k].field,
                          "needs a refinement method: give `refine` (nelder-mead, bobyqa, sbplx or cobyla)");
    options.*(kRefinedParameters[k].range) = RefinedParameter{(*bounds)[0], (*bounds)[1], 0};
  }
  // Bounds alone (finite, > 0, not inverted): place the start inside them.
  start.alpha = options.alpha ? options.alpha->low : 1;
  start.beta = options.beta ? options.beta->low : 1;
  start.gamma1 = options.gamma1 ? options.gamma1->low : 1;
  start.gamma2 = options.gamma2 ? options.gamma2->low : 1;
  validate_refinement(options, start);
}

PricingGrid PriceSettings::grid(const Scenario& scenario) const {
  // Each axis: the settings, else the scenario's grid, else its single pricing value.
  PricingGrid g;
  g.alpha = alpha ? *alpha : scenario.grid ? scenario.grid->alpha : std::vector<double>{scenario.pricing.alpha};
  g.beta = beta ? *beta : scenario.grid ? scenario.grid->beta : std::vector<double>{scenario.pricing.beta};
  return g;
}

RefinementOptions PriceSettings::refinement_options(const Scenario& scenario) const {
  RefinementOptions o;
  o.method = parse_refinement_method(refine, "refine");
  o.max_evaluations = refine_max_evaluations;
  if (o.method == RefinementMethod::None) return o;
  const PricingGrid g = grid(scenario);
  // What each parameter's bounds must contain: the grid's values of α and β, the scenario's γ.
  const std::vector<double> gamma1{scenario.pricing.gamma1}, gamma2{scenario.pricing.gamma2};
  const std::vector<double>* contain[] = {&g.alpha, &g.beta, &gamma1, &gamma2};
  for (std::size_t k = 0; k < std::size(kRefinedParameters); ++k) {
    const auto [lo, hi] = std::minmax_element(contain[k]->begin(), contain[k]->end());
    const std::optional<std::array<double, 2>>& bounds = this->*kBoundsOf[k];
    // α and β: the grid's range and spacing by default; γ only when given.
    const double spacing = contain[k]->size() > 1 ? (*hi - *lo) / static_cast<double>(contain[k]->size() - 1) : 0;
    if (!bounds) {
      if (k < 2) o.*(kRefinedParameters[k].range) = RefinedParameter{*lo, *hi, spacing};
      continue;
    }
    if ((*bounds)[0] > *lo || (*bounds)[1] < *hi)
      throw SettingsError(kRefinedParameters[k].field,
                          fmt::format("{}:{} does not contain the grid's {} {}..{}; widen the bounds or the grid",
                                      (*bounds)[0], (*bounds)[1], k < 2 ? "values" : "value", *lo, *hi));
    o.*(kRefinedParameters[k].range) = RefinedParameter{(*bounds)[0], (*bounds)[1], spacing};
  }
  return o;
}

ExactPricingOptions PriceSettings::exact_options(const Scenario& scenario) const {
  // The box: the settings' bounds, else the grid's range, else the rule's values (per-stage:
  // the range of its α_t, β_t).
  const PricingRule& rule = scenario.pricing;
  const bool grid_given = scenario.grid.has_value();
  auto range = [&](const std::optional<std::array<double, 2>>& bounds, const std::optional<std::vector<double>>& axis,
                   const std::vector<double>* grid_axis, const std::vector<double>& stage_values, double value) {
    if (bounds) return *bounds;
    const std::vector<double> one{value};
    const std::vector<double>& v = axis ? *axis : grid_axis ? *grid_axis : stage_values.empty() ? one : stage_values;
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    return std::array<double, 2>{*lo, *hi};
  };
  const std::array<double, 2> a = range(exact_alpha_bounds, alpha, grid_given ? &scenario.grid->alpha : nullptr,
                                        rule.stage_alpha, rule.alpha);
  const std::array<double, 2> b =
      range(exact_beta_bounds, beta, grid_given ? &scenario.grid->beta : nullptr, rule.stage_beta, rule.beta);
  ExactPricingOptions o;
  o.alpha_low = a[0];
  o.alpha_high = a[1];
  o.beta_low = b[0];
  o.beta_high = b[1];
  o.tolerance = exact_tolerance;
  o.max_boxes = exact_max_boxes;
  validate_exact_pricing(o);
  return o;
}

bool PriceSettings::warm_start_resolved() const {
  return warm_start.value_or(kStorageAlgorithms.parse(learn.algorithm, "algorithm") != StorageAlgorithm::NoRegret);
}

StoragePricingOptions PriceSettings::storage_options(const Scenario& scenario) const {
  LearnSettings l = learn;
  l.seed = learn.seed ? learn.seed : lower.seed;
  StoragePricingOptions o;
  o.algorithm = kStorageAlgorithms.parse(l.algorithm, "algorithm");
  o.learning = l.fictitious_play_options(scenario);
  o.mirror_descent = l.mirror_descent_options();
  o.no_regret = l.no_regret_options();
  o.learning.nashconv_tolerance = nashconv_tolerance;
  // The checkpoints' class: "auto" takes the history tree only while it is about as cheap as
  // an FP iteration (≤ 10^4 nodes), else the Markov MDP; the answer is then certified by the
  // tree once, if it fits the node limit (certify above).
  constexpr std::uint64_t kCheckpointTreeNodes = 10'000;
  if (o.learning.nashconv_options.best_response == BestResponseClass::Auto &&
      StorageGame(scenario).tree_nodes(kCheckpointTreeNodes + 1) > kCheckpointTreeNodes)
    o.learning.nashconv_options.best_response = BestResponseClass::MarkovMdp;
  o.evaluation = l.evaluation_options(o.learning.seed);
  // With cce the bound is on each point's CCE gap: its mixture is walked along the bound's paths
  // while it is learned (MixtureRelaxation), as smg learn --algorithm cce --bound does.
  if (o.algorithm == StorageAlgorithm::NoRegret && bound == kNashConvBounds.name(NashConvBound::InformationRelaxation))
    o.no_regret.cce_gap_bound = relaxation_bound_options(*this, o.learning.seed);
  o.warm_start = warm_start_resolved();
  o.warm_step_offset = warm_step_offset;
  return o;
}

Scenario without_storage(const Scenario& scenario) {
  if (!has_storage(scenario.users))
    throw Error(fmt::format("{}{}users: no group has a battery (every bmax = 0), so there is no storage to take away",
                            scenario.source, scenario.source.empty() ? "" : ": "));
  Scenario s = scenario;
  s.users = scenario.users.without_storage();
  return s;
}

Scenario priced_scenario(const Scenario& scenario, const PriceResult& result) {
  return result.without_storage ? without_storage(scenario) : scenario;
}

std::string priced_scenario_name(const Scenario& scenario, const PriceResult& result) {
  return result.without_storage ? scenario.name + " (without storage)" : scenario.name;
}

PriceResult price(const Scenario& given, const PriceSettings& settings, const ProgressCallback& progress) {
  settings.validate();
  std::optional<Scenario> stripped;
  if (settings.without_storage) stripped = without_storage(given);
  const Scenario& scenario = stripped ? *stripped : given;
  if (!scenario.leader)
    throw Error(
        fmt::format("{}{}leader: is missing; pricing needs the leader's costs ([leader] unit_cost, penalty, "
                    "target)",
                    scenario.source, scenario.source.empty() ? "" : ": "));
  const bool exact = kPriceSearches.parse(settings.search, "search") == PriceSearch::Exact;
  const bool per_stage_exact = exact && scenario.pricing.family == PriceRuleFamily::PerStage;
  if (!scenario.pricing.searchable() && !per_stage_exact)
    throw Error(fmt::format(
        "{}{}pricing.rule: is \"{}\"; smg price searches the (α, β) of the study and two-tier rules "
        "(grid and refinement){}, so it does not apply to this family; use rule = \"study\", or "
        "smg solve / smg learn to evaluate this tariff",
        scenario.source, scenario.source.empty() ? "" : ": ", kPriceRuleFamilies.name(scenario.pricing.family),
        exact ? " and the study or per-stage rule's exactly (search = exact)" : ""));
  if (settings.refine_per_stage && scenario.pricing.family != PriceRuleFamily::Study)
    throw Error(fmt::format("{}{}pricing.rule: is \"{}\"; refine_per_stage refines the study rule's best grid point "
                            "as a per-stage rule; use rule = \"study\"",
                            scenario.source, scenario.source.empty() ? "" : ": ",
                            kPriceRuleFamilies.name(scenario.pricing.family)));
  PriceResult result;
  result.without_storage = settings.without_storage;
  result.constraints = settings.constraints;
  result.grid = settings.grid(scenario);
  require_flag_prices_in_range(scenario, settings);
  const bool g2 = demand_game_applies(scenario);
  if (settings.compare && !g2)
    throw SettingsError("compare",
                        "applies to the demand game G2 (the users' demands give the bills); with storage that "
                        "matters it is not built yet");
  // The comparison's blocks fit the scenario's stages: refused before any solving.
  if (settings.compare && settings.compare_blocks)
    (void)parse_tariff_blocks(*settings.compare_blocks, scenario.chain.stages(), "compare_blocks");
  if ((g2 || exact) && settings.bound == kNashConvBounds.name(NashConvBound::InformationRelaxation))
    throw SettingsError("bound",
                        "information-relaxation applies to the storage game G1 (a learned policy); here the demand "
                        "game G2 is priced, whose answer carries its NE gap; use bound = auto or none");
  if (exact) {
    price_exactly(scenario, settings, progress, result);
  } else {
    const RefinementOptions refine = settings.refinement_options(scenario);
    if (g2) {
      price_demand_game(scenario, settings, refine, progress, result);
    } else {
      const std::optional<RelaxationBoundOptions> bound = answer_bound_options(settings, 0);
      if (bound) require_bound_work(StorageGame(scenario), *bound);  // before any solving
      price_storage_game(scenario, settings, refine, progress, result);
      bound_answers(scenario, settings, progress, result);
    }
  }
  if (settings.compare) {
    phase(progress, "comparing the answer with the flat and time-of-use tariffs, the scenario's prices and the per-stage "
                    "rule");
    result.comparison = compare_tariffs(scenario, settings, result);
  }
  return result;
}

bool searches_storage_grid(const Scenario& scenario, const PriceSettings& settings) {
  try {
    if (kPriceSearches.parse(settings.search, "search") == PriceSearch::Exact) return false;
    return !demand_game_applies(settings.without_storage ? without_storage(scenario) : scenario);
  } catch (const Error&) {
    return false;
  }
}

}  // namespace smg::app
