#include "smg/results/report_files.hpp"

#include <algorithm>
#include <system_error>

#include <fmt/format.h>

#include "smg/demand_game/lifting.hpp"
#include "smg/results/atomic_file.hpp"
#include "smg/results/demand_response_files.hpp"
#include "smg/results/metadata.hpp"
#include "smg/results/plotter.hpp"
#include "smg/results/price_files.hpp"
#include "smg/results/report_html.hpp"
#include "smg/results/solution_files.hpp"
#include "smg/results/storage_files.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/storage_profile.hpp"
#include "smg/storage_game/tracked_users.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

namespace fs = std::filesystem;

/// The action-probability figure shows at most this many classes, each at this many stages.
constexpr std::size_t kActionFigureClasses = 8;
constexpr std::size_t kActionFigureStages = 3;
/// Classes drawn in the storage-profile figure (python/smg/plots.py STORAGE_PROFILE_CLASSES).
constexpr int kStorageProfileClasses = 6;

/// The states of the action-probability figure, as the plotter's --action-states
/// C:T:LEVEL:B,... (1-based class): for each class with traces (those learn tracked), the
/// stages where its policy changed the most (tracked_users.hpp), each at the storage level the
/// final policy reaches most often there; in class and stage order.
std::string action_states(const StorageGame& game, const StorageLearning& learned) {
  std::vector<std::size_t> classes;
  for (const ActionTrace& trace : learned.traces)
    if (std::find(classes.begin(), classes.end(), trace.state.class_index) == classes.end())
      classes.push_back(trace.state.class_index);
  std::sort(classes.begin(), classes.end());
  if (classes.size() > kActionFigureClasses) classes.resize(kActionFigureClasses);
  std::string out;
  const int L = game.levels();
  for (std::size_t i : classes) {
    const std::vector<double> where = storage_distribution(game, learned.policy, i);
    const int B = game.storage_levels(i);
    // Per stage, the trace at the most reached b.
    std::vector<const ActionTrace*> at(static_cast<std::size_t>(game.stages()), nullptr);
    std::vector<double> reach(at.size(), -1);
    for (const ActionTrace& trace : learned.traces) {
      const TrackedState& s = trace.state;
      if (s.class_index != i) continue;
      const double r = where[static_cast<std::size_t>((s.t * L + s.level) * B + s.b)];
      if (r > reach[static_cast<std::size_t>(s.t)]) reach[static_cast<std::size_t>(s.t)] = r, at[s.t] = &trace;
    }
    std::vector<std::pair<double, int>> change;  // (−change, t): the largest first, ties to the earlier t
    for (int t = 0; t < game.stages(); ++t)
      if (at[static_cast<std::size_t>(t)]) change.emplace_back(-trace_change(*at[static_cast<std::size_t>(t)]), t);
    std::sort(change.begin(), change.end());
    if (change.size() > kActionFigureStages) change.resize(kActionFigureStages);
    std::vector<int> stages;
    for (const auto& [c, t] : change) stages.push_back(t);
    std::sort(stages.begin(), stages.end());
    for (int t : stages) {
      const TrackedState& s = at[static_cast<std::size_t>(t)]->state;
      out += fmt::format("{}{}:{}:{}:{}", out.empty() ? "" : ",", i + 1, t + 1, s.level + 1, s.b);
    }
  }
  return out;
}

/// Stage games where the users take less than the renewable energy (D < e) with Pr > 0.
std::size_t surplus_stage_games(const std::vector<StageOutcome>& outcomes) {
  return static_cast<std::size_t>(std::count_if(outcomes.begin(), outcomes.end(), [](const StageOutcome& o) {
    return o.probability > 0 && o.total_demand < o.e;
  }));
}

/// What the report shows, taken apart once: each job's result, or nullptr where it was not run.
struct ReportParts {
  const DemandGameSolution* equilibrium = nullptr;
  const DemandGameSolution* fip = nullptr;
  /// The pricing grid: against G2 (`pricing`) or the storage game (`storage_pricing`, and the
  /// same users without batteries, `without_storage`); `priced` is either of the first two.
  const app::PriceResult* priced = nullptr;
  const PricingSearchResult* pricing = nullptr;
  const app::PriceResult* storage_pricing = nullptr;
  const app::PriceResult* without_storage = nullptr;
  const app::LearnResult* learned = nullptr;
  const StorageLearning* learning = nullptr;
  const app::DemandResponse* response = nullptr;
};

ReportParts report_parts(const app::ReportResults& results) {
  ReportParts p;
  p.equilibrium = results.equilibrium ? &results.equilibrium->solution : nullptr;
  p.fip = results.fip ? &results.fip->solution : nullptr;
  p.priced = results.pricing ? &*results.pricing : nullptr;
  p.pricing = p.priced && !p.priced->storage_game() ? &p.priced->search : nullptr;
  p.storage_pricing = p.priced && p.priced->storage_game() ? p.priced : nullptr;
  p.without_storage = results.pricing_without_storage ? &*results.pricing_without_storage : nullptr;
  p.learned = results.learning ? &*results.learning : nullptr;
  p.learning = p.learned ? &p.learned->learning : nullptr;
  p.response = results.demand_response ? &*results.demand_response : nullptr;
  return p;
}

/// The folder of a price result: the files of `smg price` and `smg price --without-storage`.
std::string price_folder(const app::PriceResult& p) {
  return std::string(p.without_storage ? "price_without_storage" : "price");
}

/// Each job's files, as its own command writes them.
void write_job_files(const fs::path& dir, const Scenario& scenario, const app::ReportResults& results,
                     const ReportParts& parts) {
  if (parts.equilibrium)
    write_solution_files(dir / "solve", scenario, *parts.equilibrium, solve_metadata(scenario, *results.equilibrium));
  if (parts.fip) write_solution_files(dir / "fip", scenario, *parts.fip, solve_metadata(scenario, *results.fip));
  for (const app::PriceResult* p : {parts.priced, parts.without_storage})
    if (p) write_price_files(dir / price_folder(*p), scenario, *p, price_metadata(scenario, *p));
  if (parts.learned)
    write_learning_files(dir / "learn", scenario, parts.learned->game, parts.learned->learning,
                         parts.learned->evaluation, learn_metadata(scenario, *parts.learned), parts.learned->bound);
  if (!results.indicators.empty())
    write_demand_response_files(dir / "demand_response", results.indicators, parts.response,
                                demand_response_metadata(scenario, results));
}

/// The page's figures, in order, each in every format; `names` for the plotter's --figures.
struct Figures {
  ReportPage& page;
  std::vector<std::string> formats;
  std::vector<std::string> names;

  void operator()(const std::string& name, std::string title, std::string caption) {
    names.push_back(name);
    ReportFigure f{"figures/" + name + ".png", std::move(title), std::move(caption), {}};
    for (const std::string& format : formats)
      if (format != "png") f.versions.push_back("figures/" + name + "." + format);
    page.figures.push_back(std::move(f));
  }
};

/// The demand game's and the pricing grid's figures.
void g2_and_pricing_figures(Figures& figure, const Scenario& scenario, const app::ReportPlan& plan,
                            const ReportParts& parts) {
  const auto& [equilibrium, fip, priced, pricing, storage_pricing, without_storage, learned, learning, response] =
      parts;
  const bool run_g2 = plan.g2;
  const std::size_t n = plan.users;
  const std::uint64_t fip_seed = plan.seed;
  const double theta_omega = scenario.chain.level(plan.theta_level);
  const std::string prices = scenario.pricing.family == PriceRuleFamily::Study
                                 ? fmt::format("α = {:g}, β = {:g}", scenario.pricing.alpha, scenario.pricing.beta)
                                 : scenario.pricing.summary();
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
  }
  if (response) {
    figure("demand_response", "Demand response: real-time pricing against a flat tariff",
           fmt::format("Per stage, the expected total demand E[D^t], the expected price E[P^t] and the expected net "
                       "load E[D^t − e^t] (what controllable generation supplies; below 0, a renewable surplus) under "
                       "real-time pricing at the scenario's prices{} and under a flat tariff at {:.6g} ({}), the "
                       "expected renewable generation dashed. From demand_response/load_curves.csv.",
                       pricing ? " and at the leader's best prices" : "", response->flat_price,
                       response->flat_price_given ? "the scenario's [baseline] flat_price"
                                                  : "revenue-neutral: the real-time equilibrium's expected revenue "
                                                    "over its expected energy"));
    figure("demand_curve", "The users' demand against the price",
           "The users' total demand under a flat price p (a step at every θ_i: a user buys dmax when θ_i > p, else "
           "dmin), and the equilibrium of every stage game under real-time pricing (price P, total demand D; marker "
           "area proportional to its reach probability). From demand_response/demand_curve.csv, "
           "demand_response/load_curves.csv and solve/stages.csv.");
  }
  if (plan.theta_figure)
    figure("theta_demand", "θ_i against equilibrium demand",
           fmt::format("θ_i, each user's marginal utility, against its equilibrium demand d_i*(t, e) at stage t = {}, "
                       "error level ω = {:g} (e = {:g}){}. From solve/theta.npy and solve/demands.npy.",
                       plan.theta_t + 1, theta_omega, scenario.chain.energy(plan.theta_t, plan.theta_level),
                       n > 5000 ? ": the number of users at each (θ, d), θ in bins" : ", a point per user"));
  if (fip)
    figure(
        "fip_convergence", "FIP convergence",
        fmt::format("ΔV_i^k, the value a best response would gain user i at iteration k, for every user (thin) and "
                    "the maximum over users (bold). FIP from a random pure profile (seed {}) {} after {} iterations. "
                    "From fip/fip_trace.csv.",
                    fip_seed, fip->fip && fip->fip->converged ? "converged" : "did NOT converge",
                    fip->fip ? fip->fip->iterations : 0));
  if (pricing)
    figure("leader_payoff", "Leader payoff over the pricing grid",
           "The leader's payoff U at every (α, β) of the grid, with the users' equilibrium from the potential "
           "maximiser; values in the cells where they fit, the colour bar always; the best point outlined in red "
           "(and said when it lies on the grid's edge). From price/grid.csv and price/price.json.");
  if (storage_pricing) {
    const FictitiousPlayOptions& fp = storage_pricing->storage->options.learning;
    figure("leader_payoff", "Leader payoff over the pricing grid",
           fmt::format("The leader's payoff U at every (α, β) of the grid, with the users' equilibrium learned by FP + "
                       "MDP at each point ({} variant, to NashConv ≤ {:g} per user or {} iterations, {} starts); "
                       "values in the cells where they fit, the colour bar always; the best point outlined in red "
                       "(and said when it lies on the grid's edge). From price/grid.csv and price/price.json.",
                       to_string(fp.variant), fp.nashconv_tolerance.value_or(0), fp.iterations,
                       storage_pricing->storage->options.warm_start ? "warm" : "cold"));
  }
  if (without_storage) {
    figure("compare_leader_payoff", "Leader payoff over the pricing grid, the same users without batteries",
           "As the figure above, for the scenario's users with every battery taken away (bmax = 0; smg price "
           "--without-storage). From price_without_storage/grid.csv and price_without_storage/price.json.");
    figure("value_of_storage", "The value of storage to the leader",
           "Left: U with the scenario's batteries minus U without them at every (α, β) of the grid (blue: the "
           "batteries raise the leader's payoff, red: they lower it), with the best point of each (circle: with "
           "batteries, square: without). Middle and right: the expected total demand E[D^t] and the expected price "
           "E[P^t] per stage under each one's learned policy at its own best prices. From price/ and "
           "price_without_storage/ (grid.csv, price.json).");
  }
}

/// The storage game's figures: NashConv, the batteries, the action probabilities.
void learning_figures(Figures& figure, const Scenario& scenario, const app::ReportPlan& plan,
                      const ReportParts& parts) {
  const app::LearnResult* learned = parts.learned;
  const StorageLearning* learning = parts.learning;
  const std::uint64_t fip_seed = plan.seed;
  const NashConvPoint* last = learning->nashconv.empty() ? nullptr : &learning->nashconv.back();
  const ReportedNashConv final_nc =
      last ? reported_nashconv(last->sum_over_users, last->mean_per_user) : ReportedNashConv{};
  figure("nashconv", "NashConv of FP + MDP against iteration",
         fmt::format(
             "NashConv per user (the mean over users of what a best response would gain; the sum over users "
             "is in learn/nashconv.csv too) of the averaged policy π^(k+1) "
             "after k iterations of fictitious play with MDP best responses ({} variant, seed {}, checkpoints {}); "
             "log scales, iteration 0 is the uniform start. {} From learn/nashconv.csv.",
             learning->variant, fip_seed, learning->schedule,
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
    const UnitNames u(scenario.units);
    std::string totals;
    for (std::size_t i = 0; i < game.classes(); ++i)
      if (game.bmax(i) > 0)
        totals += fmt::format("{}class {}: {:.4g} ({}) worth {:.4g} ({})", totals.empty() ? "" : "; ", i + 1, lost[i],
                              u.energy, value[i], u.money);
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
  std::string tracked;
  for (std::size_t i : learned->tracked_classes) tracked += fmt::format("{}{}", tracked.empty() ? "" : ", ", i + 1);
  figure("action_probabilities", "Action-probability trajectories of FP + MDP",
         fmt::format("The classes of identical users followed — {} ({}) — each at the stages where its policy "
                     "changed the most, at the stage's likeliest renewable level ω and the storage level b the "
                     "final policy reaches most often: the probability of each action (demand d, consumption c) "
                     "under the averaged policy against iteration; actions that never reach 0.1 after the uniform "
                     "start are summed (dashed). From learn/action_probabilities.csv.",
                     tracked,
                     learned->track_users
                         ? "the classes of the users asked by --track-users"
                         : "the classes whose policy changed the most, the most changed of every storage class "
                           "among them"));
}

/// What the page leaves out, and why, and what the reader should beware of.
void notes_and_warnings(ReportPage& page, const Scenario& scenario, const app::ReportResults& results,
                        const ReportParts& parts) {
  const app::ReportPlan& plan = results.plan;
  const auto& [equilibrium, fip, priced, pricing, storage_pricing, without_storage, learned, learning, response] =
      parts;
  const bool run_g2 = plan.g2;
  const std::size_t n = plan.users;
  if (!fip && run_g2)
    page.notes.push_back(
        fmt::format("FIP (and its convergence figure) is left out: the scenario has {} users, more than "
                    "the report's limit of {} (--fip-max-users).",
                    n, plan.fip_max_users));
  if (!priced && (run_g2 || learned))
    page.notes.push_back(scenario.grid ? "The pricing search is left out: the scenario has no [leader] costs."
                                       : "The pricing search is left out: the scenario has no [pricing.grid].");
  if (storage_pricing && !without_storage)
    page.notes.push_back(has_storage(scenario.users)
                             ? "The value of storage (the same grid without the batteries) is left out: "
                               "--no-storage-comparison."
                             : "The value of storage is left out: no user has a battery (every bmax = 0).");
  if (run_g2 && !response)
    page.notes.push_back("The flat-tariff baseline (and the demand-response figures) is left out: " +
                         results.demand_response_refusal);
  page.notes.push_back(
      std::string("The average daily profile of real renewable data is left out: the report works from a "
                  "scenario, not from a time series (smg chain estimate gives a series' replicates and chain).") +
      (run_g2 ? " The renewables figure shows the scenario's own chain." : ""));
  if (!run_g2)
    page.notes.insert(
        page.notes.begin(),
        fmt::format("The demand game G2 is left out (its equilibrium by the potential maximiser, FIP, the "
                    "pricing search, the flat-tariff baseline and their figures: stages, renewables, demand "
                    "response, θ against demand, FIP convergence, leader payoff): {}. The storage game G1, learned "
                    "by FP + MDP, applies and is shown instead.",
                    plan.g2_refusal));
  if (equilibrium)
    if (const std::size_t k = surplus_stage_games(equilibrium->outcomes); k > 0)
      page.warnings.push_back(fmt::format(
          "Renewable surplus: at {} of the {} stage games the users take less than the renewable energy, so "
          "controllable generation D − e is negative (energy curtailed or sold on).{}",
          k, equilibrium->outcomes.size(),
          scenario.leader
              ? " U counts it as income: the term −C·(D − e) of the leader's payoff (docs/model.md 2.3) is then "
                "positive, as if the surplus were sold at the unit cost C."
              : ""));
  for (const app::PriceResult* p : {priced, without_storage}) {
    if (!p) continue;
    const char* whose = p->without_storage ? " without batteries" : "";
    if (p->edge.any())
      page.warnings.push_back(fmt::format(
          "The best point of the pricing grid{} lies on its edge: {}. The leader's best price may lie beyond the "
          "grid; extend [pricing.grid] past it.",
          whose, p->edge.describe()));
    if (p->storage && p->storage->unconverged() > 0)
      page.warnings.push_back(fmt::format(
          "{} of the {} points of the pricing grid{} did not reach NashConv ≤ {:g} per user within {} FP "
          "iterations: their U is that of a policy that is not yet an equilibrium (price/grid.csv, column "
          "converged).",
          p->storage->unconverged(), p->storage->grid.size(), whose,
          p->storage->options.learning.nashconv_tolerance.value_or(0), p->storage->options.learning.iterations));
  }
  if (!learned)
    page.notes.push_back(
        "The learning panels (NashConv of FP + MDP against iteration, action-probability trajectories, "
        "as smg learn draws them) are left out: the scenario has no storage (every bmax = 0) and linear "
        "utility, so the storage game G1 is the demand game G2 solved above; the report runs FP + MDP "
        "only for a scenario with storage or a utility table.");
}

/// Runs the plotting script on the files just written and checks that every figure is there.
void draw_figures(const ReportOutput& output, const fs::path& dir, const ReportParts& parts,
                  const app::ReportPlan& plan, const double theta_omega, const Figures& figures) {
  const auto& [equilibrium, fip, priced, pricing, storage_pricing, without_storage, learned, learning, response] =
      parts;
  const fs::path& script = output.plotter;
  const std::vector<std::string>& formats = figures.formats;
  const std::vector<std::string>& names = figures.names;
  const ReportPage& page = figures.page;
  std::error_code ec;
  std::string format_list;
  for (const std::string& f : formats) format_list += (format_list.empty() ? "" : ",") + f;
  std::vector<std::string> plot_args{"--out", (dir / "figures").string(), "--formats", format_list};
  if (equilibrium) plot_args.insert(plot_args.end(), {"--solve", (dir / "solve").string()});
  if (fip) plot_args.insert(plot_args.end(), {"--fip", (dir / "fip").string()});
  if (priced) plot_args.insert(plot_args.end(), {"--price", (dir / price_folder(*priced)).string()});
  if (without_storage)
    plot_args.insert(plot_args.end(), {"--compare-price", (dir / price_folder(*without_storage)).string()});
  if (response) plot_args.insert(plot_args.end(), {"--demand-response", (dir / "demand_response").string()});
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
  for (const ReportFigure& f : page.figures) {
    std::vector<std::string> files{f.file};
    files.insert(files.end(), f.versions.begin(), f.versions.end());
    for (const std::string& file : files)
      if (!fs::is_regular_file(dir / file, ec))
        throw Error(fmt::format("the plotting script {} did not write {}; index.html was not written", script.string(),
                                (dir / file).string()));
  }
}

/// The page's list of files.
void list_files(ReportPage& page, const app::ReportResults& results, const ReportParts& parts) {
  const auto& [equilibrium, fip, priced, pricing, storage_pricing, without_storage, learned, learning, response] =
      parts;
  const std::size_t n = results.plan.users;
  if (equilibrium) {
    page.files = {{"solve/summary.json", "the equilibrium (potential maximiser): key numbers and every stage game"},
                  {"solve/stages.csv",
                   "per stage game: t, level, ω, e, Pr, total demand, price, controllable generation, NE gap"}};
    if (equilibrium->has_profiles() && n <= kDemandsCsvLimit) {
      page.files.push_back({"solve/demands.csv", "per user and stage game (long format): user, t, level, ω, d_i*"});
      page.files.push_back({"solve/users.csv", "per user: θ_i and the value V̂_i"});
    }
  }
  if (equilibrium && equilibrium->has_profiles()) {
    page.files.push_back({"solve/demands.npy", "the profile d*(t, level, i) as a NumPy array (T, L, n)"});
    page.files.push_back({"solve/theta.npy", "θ_i as a NumPy array (n)"});
    page.files.push_back({"solve/values.npy", "V̂_i as a NumPy array (n)"});
  }
  if (fip) {
    page.files.push_back({"fip/summary.json", "FIP's equilibrium: key numbers and iterations"});
    page.files.push_back({"fip/fip_trace.csv", "FIP per iteration: updated user, max ΔV, potentials, ΔV_i"});
  }
  for (const app::PriceResult* p : {priced, without_storage}) {
    if (!p) continue;
    const std::string in = price_folder(*p) + "/";
    const char* whose = p->without_storage ? ", the users without batteries" : "";
    page.files.push_back({in + "price.json", fmt::format("the pricing grid and the best point with its "
                                                         "equilibrium{}",
                                                         whose)});
    page.files.push_back({in + "grid.csv", p->storage ? fmt::format("U, NashConv and FP iterations at every "
                                                                    "(α, β){}",
                                                                    whose)
                                                      : std::string("U at every (α, β)")});
    if (p->storage)
      page.files.push_back({in + "policy.json",
                            p->without_storage ? std::string("the learned policy at the best point, the users without "
                                                             "batteries")
                                               : std::string("the learned policy at the best point, readable by smg "
                                                             "evaluate --policy")});
  }
  if (!results.indicators.empty()) {
    page.files.push_back({"demand_response/indicators.json", "the indicators of every tariff (the table above)"});
    page.files.push_back({"demand_response/load_curves.csv", "per tariff and stage: E[D^t], E[P^t], E[e^t]"});
    if (response)
      page.files.push_back({"demand_response/demand_curve.csv", "the users' total demand under a flat price"});
  }
  if (learned) {
    page.files.push_back(
        {"learn/learn.json", "FP + MDP: NashConv trace, values and evaluation of the final policy, the options"});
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
}

}  // namespace

std::size_t write_report(const ReportOutput& output, const Scenario& scenario, const app::ReportResults& results) {
  const app::ReportPlan& plan = results.plan;
  // The whole report directory is written aside and replaces an earlier one at the very
  // end, or not at all (then the earlier report stays as it was).
  OutputDirectory staged(output.dir);
  const fs::path& dir = staged.path();
  const ReportParts parts = report_parts(results);
  write_job_files(dir, scenario, results, parts);

  // The figures, each drawn from the files just written.
  ReportPage page;
  page.scenario_file = output.scenario_file;
  page.scenario = &scenario;
  page.equilibrium = parts.equilibrium;
  page.learning = parts.learning;
  page.learning_values = parts.learned ? &parts.learned->evaluation : nullptr;
  page.learning_game = parts.learned ? &parts.learned->game : nullptr;
  page.learning_seed = plan.seed;
  page.learning_bound = parts.learned && parts.learned->bound ? &*parts.learned->bound : nullptr;
  page.fip = parts.fip;
  page.pricing = parts.pricing;
  page.storage_pricing = parts.storage_pricing;
  page.storage_pricing_without = parts.without_storage;
  page.indicators = &results.indicators;
  page.demand_response = parts.response;
  Figures figures{page, {"png", "svg"}, {}};
  if (output.pdf) figures.formats.emplace_back("pdf");
  g2_and_pricing_figures(figures, scenario, plan, parts);
  if (parts.learned) learning_figures(figures, scenario, plan, parts);
  notes_and_warnings(page, scenario, results, parts);

  if (output.step) output.step("drawing the figures");
  draw_figures(output, dir, parts, plan, scenario.chain.level(plan.theta_level), figures);
  list_files(page, results, parts);
  write_file_atomically(dir / "index.html", [&](std::ostream& out) { write_report_html(out, page); });
  staged.commit();
  return page.figures.size();
}

}  // namespace smg
