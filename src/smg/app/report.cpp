#include "smg/app/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <span>
#include <tuple>

#include "smg/demand_game/lifting.hpp"
#include "smg/leader/time_of_use_pricing.hpp"
#include "smg/storage_game/storage_learning.hpp"
#include "smg/util/error.hpp"

namespace smg::app {

const OptionTable<ReportSettings>& report_options() {
  static const OptionTable<ReportSettings> table = [] {
    OptionTable<ReportSettings> t;
    t.add("seed", SMG_OPTION(seed), "Seed of FIP's random initial profile and of FP + MDP's sampled episodes", {}, {},
          "the scenario's [solver] seed, else 1")
        .add("fip_max_users", SMG_OPTION(fip_max_users),
             "Run FIP for the convergence figure only up to this many users")
        .add("learn_iterations", SMG_OPTION(learn_iterations),
             "FP + MDP iterations for a scenario with storage or a utility table", NumberRule::at_least(1))
        .add("compare_blocks", SMG_OPTION(compare_blocks),
             "The blocks of the best time-of-use tariff the report compares (G2 with [leader] costs), FIRST-LAST "
             "stages (1-based) in order covering every stage once, e.g. \"1-7,8-17,18-24\"",
             {}, {},
             "the scenario's blocks when its rule is time-of-use, else the horizon cut in three (T = 24: "
             "1-8,9-16,17-24)");
    return t;
  }();
  return table;
}

void ReportSettings::validate() const {
  report_options().validate(*this);
  if (theta_stage.has_value() != theta_omega.has_value())
    throw SettingsError("theta_stage", "and `theta_omega` go together: give both or neither");
  if (track_users) {
    LearnSettings learn;
    learn.track_users = track_users;
    learn.validate();
  }
}

ReportPlan plan_report(const Scenario& scenario, const ReportSettings& settings) {
  settings.validate();
  ReportPlan plan;
  try {
    require_demand_game(scenario);
  } catch (const Error& e) {
    plan.g2_refusal = e.what();
  }
  const RenewableChain& chain = scenario.chain;
  plan.users = scenario.users_count();
  plan.fip_max_users = settings.fip_max_users;
  plan.g2 = plan.g2_refusal.empty();
  // Under time-of-use every user answers alone (solver "separable"): no FIP process to draw.
  plan.fip = plan.g2 && plan.users <= settings.fip_max_users && scenario.pricing.depends_on_demand();
  plan.pricing = scenario.grid && scenario.leader;
  plan.learn = has_storage(scenario.users) || !scenario.users.utility_tables.empty();
  plan.storage_comparison = settings.storage_comparison && plan.pricing && !plan.g2 && has_storage(scenario.users);
  plan.theta_figure = plan.g2;
  plan.seed = settings.seed.value_or(scenario.solver.seed);
  if (settings.compare_blocks) {
    if (!plan.g2 || !scenario.leader)
      throw SettingsError("compare_blocks",
                          fmt::format("the report compares a time-of-use tariff only on the demand game G2 with "
                                      "[leader] costs, and this scenario {}: leave it out",
                                      plan.g2 ? "has no [leader] section" : "is not G2 (" + plan.g2_refusal + ")"));
    (void)parse_tariff_blocks(*settings.compare_blocks, chain.stages(), "compare_blocks");
  }
  if (settings.track_users) {
    if (!plan.learn)
      throw SettingsError(
          "track_users",
          "the scenario has no storage game to learn (no storage, linear utility), so no learning panels");
    for (std::size_t u : *settings.track_users)
      if (u > plan.users)
        throw SettingsError("track_users",
                            fmt::format("user {} does not exist; the scenario has {} users", u, plan.users));
  }
  if (!settings.theta_stage) {
    plan.theta_t = 0;  // stage 1 at the error level nearest 0 (the first on a tie)
    for (int l = 1; l < chain.levels(); ++l)
      if (std::abs(chain.level(l)) < std::abs(chain.level(plan.theta_level))) plan.theta_level = l;
    return plan;
  }
  if (*settings.theta_stage < 1 || *settings.theta_stage > chain.stages())
    throw SettingsError("theta_stage", fmt::format("stage {} is not one of the scenario's, must be in 1..{}",
                                                   *settings.theta_stage, chain.stages()));
  plan.theta_t = *settings.theta_stage - 1;
  for (int l = 0; l < chain.levels(); ++l)
    if (chain.level(l) == *settings.theta_omega) {
      plan.theta_level = l;
      return plan;
    }
  std::string levels;
  for (double w : chain.level_values()) levels += (levels.empty() ? "" : ", ") + fmt::format("{:g}", w);
  throw SettingsError("theta_omega",
                      fmt::format("ω = {:g} is not an error level; the levels are {}", *settings.theta_omega, levels));
}

namespace {

/// Points of the users' flat-price demand curve drawn in the report.
constexpr int kDemandCurvePoints = 401;
/// The report adds the per-stage rule's exact optimum up to this many users.
constexpr std::size_t kPerStageComparisonUsers = 100'000;

double sum(std::span<const double> v) { return std::accumulate(v.begin(), v.end(), 0.0); }

std::string prices(const PricingRule& p) {
  return p.family == PriceRuleFamily::Study ? fmt::format("α = {:g}, β = {:g}", p.alpha, p.beta) : p.summary();
}

/// The number of users in each class of identical users.
std::vector<double> class_counts(const StorageGame& game) {
  std::vector<double> counts;
  for (std::size_t i = 0; i < game.classes(); ++i) counts.push_back(game.weight(i));
  return counts;
}

/// The settings of the report's tariff comparison: `base` comparing, on the report's time-of-use blocks.
PriceSettings comparison_settings(PriceSettings base, const ReportSettings& settings) {
  base.compare = true;
  base.compare_blocks = settings.compare_blocks;
  return base;
}

/// The flat-tariff baseline and the indicators of every tariff solved.
void demand_response(const Scenario& scenario, ReportResults& r) {
  const int T = scenario.chain.stages();
  if (r.equilibrium) {
    const DemandGameSolution& eq = r.equilibrium->solution;
    r.indicators.push_back({"rtp", "real-time pricing at the scenario's prices (" + prices(eq.pricing) + ")",
                            demand_response_indicators(eq.outcomes, T, scenario.leader, sum(eq.values))});
    r.indicators.back().indicators.bills = group_bills(scenario.users, eq);
    if (r.pricing && r.pricing->search.best_solution) {
      const DemandGameSolution& best = *r.pricing->search.best_solution;
      r.indicators.push_back({"rtp_best",
                              "real-time pricing at the leader's best prices (" + prices(best.pricing) + ")",
                              demand_response_indicators(best.outcomes, T, scenario.leader, sum(best.values))});
      r.indicators.back().indicators.bills = group_bills(scenario.users, best);
    }
    if (r.per_stage_best) r.indicators.push_back(*r.per_stage_best);
    try {
      DemandResponse d;
      d.flat_price_given = scenario.baseline_flat_price.has_value();
      d.flat_price = d.flat_price_given ? *scenario.baseline_flat_price : revenue_neutral_flat_price(eq.outcomes);
      d.flat = flat_tariff_response(scenario, d.flat_price);
      // Up to a little beyond the last price anybody pays or would pay (night-time prices with
      // no demand can be far higher).
      double top = d.flat_price;
      for (const StageOutcome& o : eq.outcomes)
        if (o.total_demand > 0) top = std::max(top, o.price);
      top = 1.1 * std::max(top, *std::max_element(scenario.users.theta.begin(), scenario.users.theta.end()));
      for (int k = 0; k < kDemandCurvePoints; ++k) d.curve_prices.push_back(top * k / (kDemandCurvePoints - 1));
      d.curve_demand = flat_tariff_demand_curve(scenario.users, d.curve_prices);
      r.indicators.push_back(
          {"flat",
           fmt::format("flat tariff at {:.6g} ({})", d.flat_price,
                       d.flat_price_given ? "the scenario's [baseline] flat_price" : "revenue-neutral"),
           demand_response_indicators(d.flat.outcomes, T, scenario.leader, sum(d.flat.values))});
      r.indicators.back().indicators.bills = group_bills(scenario.users, d.flat, T);
      if (r.time_of_use_best) r.indicators.push_back(*r.time_of_use_best);
      r.demand_response = std::move(d);
    } catch (const Error& e) {
      r.demand_response_refusal = e.what();
    }
  }
  if (r.learning)
    r.indicators.push_back(
        {"learned",
         "the storage game's policy learned by FP + MDP at the scenario's prices (" + prices(scenario.pricing) + ")",
         demand_response_indicators(r.learning->evaluation, T, class_counts(r.learning->game))});
  if (r.learning)
    r.indicators.back().indicators.bills =
        group_bills(scenario.users, r.learning->game.user_classes(), r.learning->evaluation.bills);
  for (const auto& [priced, tariff, label] :
       {std::tuple{&r.pricing, "learned_best", "the storage game's policy at the leader's best prices"},
        std::tuple{&r.pricing_without_storage, "learned_best_without_storage",
                   "without batteries, the policy at the leader's best prices"}}) {
    if (!*priced || !(*priced)->storage) continue;
    const StorageEquilibrium& best = (*priced)->storage->best;
    const StorageGame game(priced_scenario(scenario, **priced));  // its classes of identical users
    r.indicators.push_back({tariff, fmt::format("{} ({})", label, prices(best.pricing)),
                            demand_response_indicators(best.evaluation, T, class_counts(game))});
    r.indicators.back().indicators.bills = group_bills(scenario.users, game.user_classes(), best.evaluation.bills);
  }
}

}  // namespace

ReportResults run_report(const Scenario& scenario, const ReportSettings& settings, const ProgressCallback& progress) {
  ReportResults r;
  r.plan = plan_report(scenario, settings);
  const ReportPlan& plan = r.plan;
  auto step = [&](const std::string& what) {
    if (progress) progress({what, 0, 0, {}, true});
  };
  if (plan.g2) {
    // A rule not affine in D (two-tier) has no exact potential: best-response dynamics (docs/model.md 3.3a).
    const bool affine = scenario.pricing.affine();
    step(fmt::format("solving the demand game for {} users ({})", plan.users,
                     affine ? "potential maximiser" : "best-response dynamics, general game"));
    SolveSettings s;
    s.lower.solver = affine ? "potential" : "fip";
    r.equilibrium = solve(scenario, s);
  }
  if (plan.fip) {
    step(fmt::format("running FIP on {} users (convergence figure)", plan.users));
    SolveSettings s;
    s.lower.solver = "fip";
    s.lower.seed = plan.seed;
    s.record_delta_v = true;  // fip/fip_trace.csv
    r.fip = solve(scenario, s, progress);
  }
  if (plan.pricing) {
    step(fmt::format("searching the pricing grid ({} × {} points{})", scenario.grid->alpha.size(),
                     scenario.grid->beta.size(), plan.g2 ? "" : ", FP + MDP at each"));
    PriceSettings s;
    s.lower.solver = scenario.pricing.affine() ? "potential" : "fip";
    s.learn.seed = plan.seed;
    r.pricing = price(scenario, s, progress);
    // On G2 with the study rule: also the per-stage rule at its exact optimum over the grid's box
    // (a column of the demand-response table, a curve of its figure), for populations whose
    // exact search stays short (its boxes grow with the users' demand levels).
    if (plan.g2 && scenario.pricing.family == PriceRuleFamily::Study && scenario.pricing.affine() &&
        plan.users <= kPerStageComparisonUsers) {
      step("the per-stage rule at its exact optimum over the grid's box");
      for (TariffIndicators& t : compare_tariffs(scenario, comparison_settings(s, settings), *r.pricing)) {
        if (t.tariff == "per_stage_best")
          r.per_stage_best = TariffIndicators{"rtp_per_stage_best", "real-time pricing by " + t.label,
                                              std::move(t.indicators)};
        if (t.tariff == "time_of_use_best" && scenario.leader && r.equilibrium)  // the comparison holds it too
          r.time_of_use_best = TariffIndicators{"tou_best", t.label, std::move(t.indicators), std::move(t.optimum)};
      }
    }
    if (plan.storage_comparison) {
      step("searching the same grid for the same users without batteries");
      s.without_storage = true;
      r.pricing_without_storage = price(scenario, s, progress);
    }
  }
  // On G2 with leader costs: the time-of-use tariff at its exact optimum (one sort of the users,
  // then linear) on the scenario's own blocks under rule = "time-of-use", else night, day, evening.
  if (plan.g2 && scenario.leader && r.equilibrium && !r.time_of_use_best) {
    step("the time-of-use tariff at its exact optimum");
    TariffIndicators t =
        time_of_use_comparison(scenario, comparison_settings(PriceSettings{}, settings), DemandGameOptions{});
    r.time_of_use_best = TariffIndicators{"tou_best", t.label, std::move(t.indicators), std::move(t.optimum)};
  }
  if (plan.learn) {
    step(fmt::format("learning the storage game by FP + MDP ({} iterations)", settings.learn_iterations));
    LearnSettings s;
    s.iterations = settings.learn_iterations;
    s.seed = plan.seed;
    s.track_users = settings.track_users;
    // The final policy's NashConv bound beside its NashConv (docs/model.md 4.8), as
    // `smg learn --bound information-relaxation`: a certificate at any size.
    s.bound = kNashConvBounds.name(NashConvBound::InformationRelaxation);
    try {
      r.learning = learn(scenario, s, progress);
    } catch (const SettingsError& e) {
      // The iterations are the report's `learn_iterations`; the checkpoints are not its to set.
      if (e.key() != "iterations") throw;
      std::string detail = e.detail();
      if (detail.ends_with(kCheckpointMemoryAdvice))
        detail.replace(detail.size() - std::strlen(kCheckpointMemoryAdvice), std::string::npos,
                       "reduce `learn_iterations`");
      throw SettingsError("learn_iterations", detail);
    }
  }
  demand_response(scenario, r);
  return r;
}

}  // namespace smg::app
