#include "smg/app/report.hpp"

#include <cmath>

#include "smg/demand_game/lifting.hpp"
#include "smg/io/solution_files.hpp"
#include "smg/model/error.hpp"

namespace smg::app {

void ReportSettings::validate() const {
  if (learn_iterations < 1)
    throw SettingsError("learn_iterations", fmt::format("value {} is not allowed, must be ≥ 1", learn_iterations));
  if (theta_stage.has_value() != theta_omega.has_value())
    throw SettingsError("theta_stage", "and `theta_omega` go together: give both or neither");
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
  plan.fip = plan.g2 && plan.users <= settings.fip_max_users;
  plan.pricing = plan.g2 && scenario.grid && scenario.leader;
  plan.learn = has_storage(scenario.users) || !scenario.users.utility_tables.empty();
  plan.theta_figure = plan.g2 && plan.users <= kDemandsCsvLimit;
  plan.seed = settings.seed.value_or(scenario.solver.seed);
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

ReportResults run_report(const Scenario& scenario, const ReportSettings& settings, const ProgressCallback& progress) {
  ReportResults r;
  r.plan = plan_report(scenario, settings);
  const ReportPlan& plan = r.plan;
  auto step = [&](const std::string& what) {
    if (progress) progress({what, 0, 0, {}, true});
  };
  if (plan.g2) {
    step(fmt::format("solving the demand game for {} users (potential maximiser)", plan.users));
    SolveSettings s;
    s.lower.solver = "potential";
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
    step(fmt::format("searching the pricing grid ({} × {} points)", scenario.grid->alpha.size(),
                     scenario.grid->beta.size()));
    PriceSettings s;
    s.lower.solver = "potential";
    r.pricing = price(scenario, s, progress);
  }
  if (plan.learn) {
    step(fmt::format("learning the storage game by FP + MDP ({} iterations)", settings.learn_iterations));
    LearnSettings s;
    s.iterations = settings.learn_iterations;
    s.seed = plan.seed;
    r.learning = learn(scenario, s, progress);
  }
  return r;
}

}  // namespace smg::app
