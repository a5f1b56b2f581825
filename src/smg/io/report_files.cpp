#include "smg/io/report_files.hpp"

#include <algorithm>
#include <system_error>

#include <fmt/format.h>

#include "smg/io/atomic_file.hpp"
#include "smg/io/plotter.hpp"
#include "smg/io/price_files.hpp"
#include "smg/io/report_html.hpp"
#include "smg/io/solution_files.hpp"
#include "smg/io/storage_files.hpp"
#include "smg/model/error.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/storage_profile.hpp"

namespace smg {
namespace {

namespace fs = std::filesystem;

/// The action-probability figure shows at most this many classes × stages.
constexpr int kActionFigureClasses = 3, kActionFigureStages = 3;
/// Classes drawn in the storage-profile figure (python/smg_plots.py STORAGE_PROFILE_CLASSES).
constexpr int kStorageProfileClasses = 6;

/// The states of the action-probability figure: for each of the first classes and stages,
/// the tracked state (class, t, likeliest level) at the storage level b the final policy
/// reaches most often; as the plotter's --action-states C:T:LEVEL:B,... (1-based).
std::string action_states(const StorageGame& game, const FictitiousPlayResult& learned) {
  std::string out;
  const int L = game.levels();
  for (std::size_t i = 0; i < std::min<std::size_t>(game.classes(), kActionFigureClasses); ++i) {
    const std::vector<double> where = storage_distribution(game, learned.policy, i);
    const int B = game.storage_levels(i);
    for (int t = 0; t < std::min(game.stages(), kActionFigureStages); ++t) {
      const ActionTrace* best = nullptr;
      double reach = -1;
      for (const ActionTrace& trace : learned.traces) {
        const TrackedState& s = trace.state;
        if (s.class_index != i || s.t != t) continue;
        const double r = where[static_cast<std::size_t>((t * L + s.level) * B + s.b)];
        if (r > reach) reach = r, best = &trace;
      }
      if (best)
        out += fmt::format("{}{}:{}:{}:{}", out.empty() ? "" : ",", i + 1, t + 1, best->state.level + 1, best->state.b);
    }
  }
  return out;
}

}  // namespace

std::size_t write_report(const ReportOutput& output, const Scenario& scenario, const app::ReportResults& results) {
  const app::ReportPlan& plan = results.plan;
  auto step = [&](const std::string& what) {
    if (output.step) output.step(what);
  };
  // The whole report directory is written aside and replaces an earlier one at the very
  // end, or not at all (then the earlier report stays as it was).
  OutputDirectory staged(output.dir);
  const fs::path& dir = staged.path();
  std::error_code ec;

  const DemandGameSolution* equilibrium = results.equilibrium ? &results.equilibrium->solution : nullptr;
  const DemandGameSolution* fip = results.fip ? &results.fip->solution : nullptr;
  const PricingSearchResult* pricing = results.pricing ? &results.pricing->search : nullptr;
  const app::LearnResult* learned = results.learning ? &*results.learning : nullptr;
  if (equilibrium) write_solution_files(dir / "solve", scenario, *equilibrium);
  if (fip) write_solution_files(dir / "fip", scenario, *fip);
  if (pricing) write_price_files(dir / "price", scenario, *results.pricing);
  if (learned) write_learning_files(dir / "learn", scenario, learned->game, learned->learning, learned->evaluation);

  const bool run_g2 = plan.g2;
  const std::size_t n = plan.users;
  const std::uint64_t fip_seed = plan.seed;
  const double theta_omega = scenario.chain.level(plan.theta_level);
  const FictitiousPlayResult* learning = learned ? &learned->learning : nullptr;
  const fs::path& script = output.plotter;
  // The figures, each drawn from the files just written.
  ReportPage page;
  page.scenario_file = output.scenario_file;
  page.scenario = &scenario;
  page.equilibrium = equilibrium;
  page.learning = learning;
  page.learning_values = learned ? &learned->evaluation : nullptr;
  page.learning_game = learned ? &learned->game : nullptr;
  page.learning_seed = fip_seed;
  page.fip = fip;
  page.pricing = pricing;
  const std::string prices = fmt::format("α = {:g}, β = {:g}", scenario.pricing.alpha, scenario.pricing.beta);
  std::vector<std::string> names;
  auto figure = [&](const std::string& name, std::string title, std::string caption) {
    names.push_back(name);
    page.figures.push_back({"figures/" + name + ".png", std::move(title), std::move(caption)});
  };
  if (run_g2) {
    figure("stages", "Expected total demand, price and controllable generation per stage",
           fmt::format(
               "The equilibrium of the potential maximiser at the scenario's prices ({}): bold, the expectation over "
               "the renewable error levels (reach probabilities from p¹); thin, each level.{} From "
               "solve/stages.csv{}.",
               prices, pricing ? " Dashed: the expectation at the leader's best prices on the grid." : "",
               pricing ? " and price/price.json" : ""));
    figure("renewables", "Renewable forecast and forecast-error levels",
           "The scenario's renewable chain: the forecast ê^t, the band spanned by the error levels and the realised "
           "e^t = ê^t + ω at every level (marker area proportional to its reach probability). From solve/stages.csv.");
    if (plan.theta_figure)
      figure("theta_demand", "θ_i against equilibrium demand",
             fmt::format(
                 "One point per user: its marginal utility θ_i and its equilibrium demand d_i*(t, e) at stage t = {}, "
                 "error level ω = {:g} (e = {:g}). From solve/demands.csv.",
                 plan.theta_t + 1, theta_omega, scenario.chain.energy(plan.theta_t, plan.theta_level)));
    else
      page.notes.push_back(
          fmt::format("The θ-against-demand figure is left out: with {} users solve/demands.csv is not "
                      "written (above {} users only demands.npy carries the profile).",
                      n, kDemandsCsvLimit));
  }
  if (fip)
    figure(
        "fip_convergence", "FIP convergence",
        fmt::format("ΔV_i^k, the value a best response would gain user i at iteration k, for every user (thin) and "
                    "the maximum over users (bold). FIP from a random pure profile (seed {}) {} after {} iterations. "
                    "From fip/fip_trace.csv.",
                    fip_seed, fip->fip && fip->fip->converged ? "converged" : "did NOT converge",
                    fip->fip ? fip->fip->iterations : 0));
  else if (run_g2)
    page.notes.push_back(
        fmt::format("FIP (and its convergence figure) is left out: the scenario has {} users, more than "
                    "the report's limit of {} (--fip-max-users).",
                    n, plan.fip_max_users));
  if (pricing)
    figure(
        "leader_payoff", "Leader payoff over the pricing grid",
        "The leader's payoff U at every (α, β) of the grid, with the users' equilibrium from the potential maximiser; "
        "the best point is outlined in red. From price/grid.csv and price/price.json.");
  else if (run_g2)
    page.notes.push_back(scenario.grid ? "The pricing search is left out: the scenario has no [leader] costs."
                                       : "The pricing search is left out: the scenario has no [pricing.grid].");
  page.notes.push_back(
      std::string("The average daily profile of real renewable data is left out: the report works from a "
                  "scenario, not from a time series (smg chain estimate gives a series' replicates and chain).") +
      (run_g2 ? " The renewables figure shows the scenario's own chain." : ""));
  if (!run_g2)
    page.notes.insert(
        page.notes.begin(),
        fmt::format("The demand game G2 is left out (its equilibrium by the potential maximiser, FIP, the "
                    "pricing search and their figures: stages, renewables, θ against demand, FIP "
                    "convergence, leader payoff): {}. The storage game G1, learned by FP + MDP, applies "
                    "and is shown instead.",
                    plan.g2_refusal));
  if (learned) {
    const NashConvPoint* last = learning->nashconv.empty() ? nullptr : &learning->nashconv.back();
    const ReportedNashConv final_nc =
        last ? reported_nashconv(last->sum_over_users, last->mean_per_user) : ReportedNashConv{};
    figure("nashconv", "NashConv of FP + MDP against iteration",
           fmt::format(
               "NashConv per user (the mean over users of what a best response would gain; the sum over users "
               "is in learn/nashconv.csv too) of the averaged policy π^(k+1) "
               "after k iterations of fictitious play with MDP best responses ({} variant, seed {}, checkpoints {}); "
               "log scales, iteration 0 is the uniform start. {} From learn/nashconv.csv.",
               to_string(learning->variant), fip_seed, learning->schedule,
               last ? fmt::format("Best responses: {}; final NashConv {:.6g} per user ({:.6g} summed over users) "
                                  "at iteration {}.",
                                  last->method, final_nc.mean_per_user, final_nc.sum_over_users, last->iteration)
                    : std::string("NashConv was not computed.")));
    const StorageGame& game = learned->game;
    if (has_storage_profile(game)) {
      // The expected losses over the horizon per battery class, for the caption.
      std::vector<double> lost(game.classes(), 0.0), value(game.classes(), 0.0);
      for (const StorageProfileRow& r : storage_profile(game, learning->policy, learned->evaluation))
        lost[r.class_index] += r.probability * r.lost, value[r.class_index] += r.probability * r.loss_value;
      std::string totals;
      for (std::size_t i = 0; i < game.classes(); ++i)
        if (game.bmax(i) > 0)
          totals += fmt::format("{}class {}: {:.4g} units worth {:.4g}", totals.empty() ? "" : "; ", i + 1, lost[i],
                                value[i]);
      figure("storage_profile", "Batteries under the learned policy: state of charge, flows and losses",
             fmt::format("For each class with a battery or own generation (the first {}), a member's expected state "
                         "of charge at the start of each stage (bold: over the renewable levels; thin: given each "
                         "level), the expected charge and discharge (bars), own generation and the expected renewable "
                         "energy; right, the expected energy lost to conversion and standing losses per stage, own "
                         "generation curtailed, what the lost energy would cost at the stage's expected price, and "
                         "the storage costs paid. Expected losses per member over the horizon: {}. From "
                         "learn/storage_profile.csv.",
                         kStorageProfileClasses, totals.empty() ? "none (no battery)" : totals));
    }
    figure("action_probabilities", "Action-probability trajectories of FP + MDP",
           fmt::format("At chosen states (class of identical users, stage t, renewable level ω, storage level b) — "
                       "for each of the first classes and stages, the likeliest level of the stage and the storage "
                       "level the final policy "
                       "reaches most often — the probability of each action (demand d, consumption c) under the "
                       "averaged policy against iteration; actions that never reach 0.1 after the uniform start are "
                       "summed (dashed). From learn/action_probabilities.csv."));
  } else {
    page.notes.push_back(
        "The learning panels (NashConv of FP + MDP against iteration, action-probability trajectories, "
        "as smg learn draws them) are left out: the scenario has no storage (every bmax = 0) and linear "
        "utility, so the storage game G1 is the demand game G2 solved above; the report runs FP + MDP "
        "only for a scenario with storage or a utility table.");
  }

  step("drawing the figures");
  std::vector<std::string> plot_args{"--out", (dir / "figures").string()};
  if (equilibrium) plot_args.insert(plot_args.end(), {"--solve", (dir / "solve").string()});
  if (fip) plot_args.insert(plot_args.end(), {"--fip", (dir / "fip").string()});
  if (pricing) plot_args.insert(plot_args.end(), {"--price", (dir / "price").string()});
  if (learned) {
    plot_args.insert(plot_args.end(), {"--learn", (dir / "learn").string()});
    const std::string states = action_states(learned->game, *learning);
    if (!states.empty()) plot_args.insert(plot_args.end(), {"--action-states", states});
  }
  std::string list;
  for (const std::string& name : names) list += (list.empty() ? "" : ",") + name;
  plot_args.insert(plot_args.end(),
                   {"--figures", list, "--theta-stage", fmt::format("{},{}", plan.theta_t + 1, theta_omega)});
  run_plotter(output.python, script, plot_args);
  for (const ReportFigure& f : page.figures)
    if (!fs::is_regular_file(dir / f.file, ec))
      throw Error(fmt::format("the plotting script {} did not write {}; index.html was not written", script.string(),
                              (dir / f.file).string()));

  if (equilibrium) {
    page.files = {
        {"solve/summary.json", "the equilibrium (potential maximiser): key numbers and every stage game"},
        {"solve/stages.csv", "per stage game: t, ω, e, Pr, total demand, price, controllable generation, NE gap"}};
    if (equilibrium->has_profiles() && n <= kDemandsCsvLimit)
      page.files.push_back({"solve/demands.csv", "per user: θ, value V̂_i and d_i*(t, ω) at every stage game"});
  }
  if (equilibrium && equilibrium->has_profiles())
    page.files.push_back({"solve/demands.npy", "the profile d*(t, ω, i) as a NumPy array (T, L, n)"});
  if (fip) {
    page.files.push_back({"fip/summary.json", "FIP's equilibrium: key numbers and iterations"});
    page.files.push_back({"fip/fip_trace.csv", "FIP per iteration: updated user, max ΔV, potentials, ΔV_i"});
  }
  if (pricing) {
    page.files.push_back({"price/price.json", "the pricing grid and the best point with its equilibrium"});
    page.files.push_back({"price/grid.csv", "U at every (α, β)"});
  }
  if (learned) {
    page.files.push_back(
        {"learn/learn.json", "FP + MDP: NashConv trace, values and evaluation of the final policy, the policy"});
    page.files.push_back(
        {"learn/nashconv.csv", "NashConv per checkpoint (summed over users and per user) and the best responses used"});
    page.files.push_back({"learn/classes.csv", "the classes of identical users: count, parameters, final value"});
    page.files.push_back(
        {"learn/action_probabilities.csv", "every action's probability at the tracked states, per checkpoint"});
    page.files.push_back({"learn/policy.csv", "the final averaged policy per class (actions with p > 0)"});
    page.files.push_back({"learn/policy.json", "the same policy, readable by smg evaluate --policy"});
    if (has_storage_profile(learned->game))
      page.files.push_back({"learn/storage_profile.csv",
                            "per class with a battery or own generation, stage and level: expected state of charge, "
                            "charge, discharge, losses, curtailment, storage costs and the value of the losses"});
  }
  write_file_atomically(dir / "index.html", report_html(page));
  staged.commit();
  return page.figures.size();
}

}  // namespace smg
