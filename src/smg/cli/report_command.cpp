// smg report FILE --out DIR: runs the solves a scenario asks for, writes their result
// files, has python/smg_plots.py draw the figures from those files and writes
// DIR/index.html (docs/report.md).
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "smg/cli/commands.hpp"
#include "smg/cli/common.hpp"
#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/demand_game/lifting.hpp"
#include "smg/io/atomic_file.hpp"
#include "smg/io/report_html.hpp"
#include "smg/io/scenario_file.hpp"
#include "smg/io/solution_files.hpp"
#include "smg/io/storage_files.hpp"
#include "smg/leader/pricing_search.hpp"
#include "smg/model/error.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/fictitious_play.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/storage_profile.hpp"

extern char** environ;

namespace smg::cli {
namespace {

namespace fs = std::filesystem;

/// FIP runs in the report only up to this many users unless --fip-max-users says otherwise
/// (FIP costs O(n·T·L) per iteration and needs O(n) iterations; its trace holds n·K numbers).
constexpr std::size_t kFipMaxUsers = 500;
/// FP + MDP iterations of the learning figures unless --learn-iterations says otherwise.
constexpr std::int64_t kLearnIterations = 1000;
/// The action-probability figure shows at most this many users × stages.
constexpr int kActionFigureUsers = 3, kActionFigureStages = 3;
// Classes drawn in the storage-profile figure (python/smg_plots.py STORAGE_PROFILE_CLASSES).
constexpr int kStorageProfileClasses = 6;

struct ReportArgs {
  std::string file;
  std::string out;
  std::string plotter;
  std::string python = "/usr/bin/python3";
  std::size_t fip_max_users = kFipMaxUsers;
  std::int64_t learn_iterations = kLearnIterations;
  std::optional<std::uint64_t> seed;
  std::string theta_stage;
  bool quiet = false;
};

/// The plotting script: --plotter, else the one in the source tree smg was built from.
fs::path find_plotter(const ReportArgs& args) {
  const fs::path script = !args.plotter.empty() ? fs::path(args.plotter) : fs::path(SMG_PLOTTER_DEFAULT);
  std::error_code ec;
  if (!fs::is_regular_file(script, ec))
    throw Error("--plotter", fmt::format("the plotting script {} does not exist; give its path, e.g. --plotter "
                                         "/path/to/smg/python/smg_plots.py",
                                         script.string()));
  return script;
}

void check_python(const std::string& python) {
  if (python.find('/') != std::string::npos && access(python.c_str(), X_OK) != 0)
    throw Error("--python", fmt::format("{} is not an executable Python ({}); install Debian's python3-matplotlib "
                                        "(scripts/setup.sh) or give --python PATH",
                                        python, std::strerror(errno)));
}

/// The stage game of the θ-against-demand figure: stage t (1-based) and level index l.
struct StageGameIndex {
  int t = 1;
  int l = 0;
};

/// --theta-stage T,OMEGA, else stage 1 at the error level nearest 0 (the first on a tie).
StageGameIndex theta_stage(const ReportArgs& args, const RenewableChain& chain) {
  if (args.theta_stage.empty()) {
    int best = 0;
    for (int l = 1; l < chain.levels(); ++l)
      if (std::abs(chain.level(l)) < std::abs(chain.level(best))) best = l;
    return {1, best};
  }
  const std::vector<double> v = parse_list(args.theta_stage, "--theta-stage");
  if (v.size() != 2 || v[0] != std::floor(v[0]) || v[0] < 1 || v[0] > chain.stages())
    throw Error("--theta-stage",
                fmt::format("\"{}\" must be T,OMEGA with T a stage from 1 to {}", args.theta_stage, chain.stages()));
  for (int l = 0; l < chain.levels(); ++l)
    if (chain.level(l) == v[1]) return {static_cast<int>(v[0]), l};
  std::string levels;
  for (double w : chain.level_values()) levels += (levels.empty() ? "" : ", ") + fmt::format("{:g}", w);
  throw Error("--theta-stage", fmt::format("ω = {:g} is not an error level; the levels are {}", v[1], levels));
}

/// Why the demand game G2 does not apply to the scenario ("" if it does): it needs linear
/// utility, and with storage a liftable population (SPEC 5.4).
std::string g2_refusal(const Scenario& scenario) {
  try {
    require_demand_game(scenario.users, scenario.chain);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

/// The states of the action-probability figure: for each of the first classes and stages,
/// the tracked state (class, t, likeliest level) at the storage level b the final policy
/// reaches most often; as the plotter's --action-states C:T:LEVEL:B,... (1-based).
std::string action_states(const StorageGame& game, const FictitiousPlayResult& learned) {
  std::string out;
  const int L = game.levels();
  for (std::size_t i = 0; i < std::min<std::size_t>(game.classes(), kActionFigureUsers); ++i) {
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

/// Runs `python script ARGS`, its stdout and stderr going to ours. Throws unless it exits 0.
void run_plotter(const std::string& python, const fs::path& script, const std::vector<std::string>& arguments) {
  std::vector<std::string> words{python, script.string()};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, python.c_str(), nullptr, nullptr, argv.data(), environ);
  if (spawned != 0)
    throw Error("--python", fmt::format("cannot run {} ({}); install Debian's python3-matplotlib (scripts/setup.sh) or "
                                        "give --python PATH",
                                        python, std::strerror(spawned)));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw Error(fmt::format("waiting for the plotting script failed ({})", std::strerror(errno)));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw Error(fmt::format("the plotting script {} failed ({}); its message is above. index.html was not written",
                            script.string(),
                            WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                              : fmt::format("killed by signal {}", WTERMSIG(status))));
}

void run_report(const ReportArgs& args) {
  // Everything is checked before anything is written.
  const Scenario scenario = load_scenario(args.file);
  const bool storage = has_storage(scenario.users);
  const bool utility_table = !scenario.users.utility_tables.empty();
  // G2 (potential maximiser, FIP, pricing) where it applies; FP + MDP on the storage game G1
  // where G1 differs from G2: with storage or a nonlinear utility.
  const std::string g2_refused = g2_refusal(scenario);
  const bool run_g2 = g2_refused.empty();
  const bool run_learn = storage || utility_table;
  if (args.learn_iterations < 1)
    throw Error("--learn-iterations", fmt::format("value {} is not allowed, must be ≥ 1", args.learn_iterations));
  std::optional<StorageGame> game;
  if (run_learn) game.emplace(scenario);
  const fs::path script = find_plotter(args);
  check_python(args.python);
  const StageGameIndex theta = theta_stage(args, scenario.chain);
  const double theta_omega = scenario.chain.level(theta.l);
  const std::uint64_t fip_seed = args.seed.value_or(scenario.solver.seed);
  const std::size_t n = scenario.users_count();
  const bool run_fip = run_g2 && n <= args.fip_max_users;
  const bool run_pricing = run_g2 && scenario.grid && scenario.leader;
  const bool theta_figure = run_g2 && n <= kDemandsCsvLimit;

  const bool talk = !args.quiet && isatty(fileno(stderr));
  auto step = [&](const std::string& what) {
    if (talk) fmt::print(stderr, "smg report: {}\n", what);
  };

  const fs::path dir(args.out);
  ensure_directory(dir);
  // A page from an earlier run must not outlive this run's result files: it is written
  // again, whole, at the very end, or not at all.
  std::error_code ec;
  fs::remove(dir / "index.html", ec);
  if (ec) throw Error(fmt::format("{}: cannot remove the old page ({})", (dir / "index.html").string(), ec.message()));

  std::optional<DemandGameSolver> solver;
  std::optional<DemandGameSolution> equilibrium;
  if (run_g2) {
    solver.emplace(scenario);
    step(fmt::format("solving the demand game for {} users (potential maximiser)", n));
    DemandGameOptions potential;
    potential.solver = DemandSolverKind::Potential;
    equilibrium = solver->solve(scenario.pricing, potential);
    write_solution_files(dir / "solve", scenario, *equilibrium);
  }

  std::optional<DemandGameSolution> fip;
  if (run_fip) {
    step(fmt::format("running FIP on {} users (convergence figure)", n));
    DemandGameOptions o;
    o.solver = DemandSolverKind::Fip;
    o.fip.seed = fip_seed;
    o.fip.tolerance = scenario.solver.tolerance;
    o.fip.max_iterations = scenario.solver.max_iterations;
    o.fip.progress = fip_progress_reporter(args.quiet);
    fip = solver->solve(scenario.pricing, o);
    if (o.fip.progress) fmt::print(stderr, "\n");
    write_solution_files(dir / "fip", scenario, *fip);
  }

  std::optional<PricingSearchResult> pricing;
  if (run_pricing) {
    step(fmt::format("searching the pricing grid ({} × {} points)", scenario.grid->alpha.size(),
                     scenario.grid->beta.size()));
    PricingSearchOptions o;
    o.lower.solver = DemandSolverKind::Potential;
    o.progress = progress_reporter(args.quiet, "pricing grid point");
    pricing = search_pricing(scenario, *solver, *scenario.grid, o);
    write_pricing_files(dir / "price", scenario, *pricing);
  }

  // FP + MDP exactly as smg learn runs it (default options but the iterations and the seed).
  std::optional<FictitiousPlayResult> learned;
  std::optional<ProfileEvaluation> learned_values;
  if (run_learn) {
    step(fmt::format("learning the storage game by FP + MDP ({} iterations)", args.learn_iterations));
    FictitiousPlayOptions o;
    o.iterations = args.learn_iterations;
    o.seed = fip_seed;
    o.progress = progress_reporter(args.quiet, "FP+MDP iteration");
    learned = fictitious_play(*game, o);
    EvaluationOptions e;
    e.seed = fip_seed;
    learned_values = evaluate_profile(*game, learned->policy, e);
    write_learning_files(dir / "learn", scenario, *game, *learned, *learned_values);
  }

  // The figures, each drawn from the files just written.
  ReportPage page;
  page.scenario_file = args.file;
  page.scenario = &scenario;
  page.equilibrium = equilibrium ? &*equilibrium : nullptr;
  page.learning = learned ? &*learned : nullptr;
  page.learning_values = learned_values ? &*learned_values : nullptr;
  page.learning_game = learned ? &*game : nullptr;
  page.learning_seed = fip_seed;
  page.fip = fip ? &*fip : nullptr;
  page.pricing = pricing ? &*pricing : nullptr;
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
    if (theta_figure)
      figure("theta_demand", "θ_i against equilibrium demand",
             fmt::format(
                 "One point per user: its marginal utility θ_i and its equilibrium demand d_i*(t, e) at stage t = {}, "
                 "error level ω = {:g} (e = {:g}). From solve/demands.csv.",
                 theta.t, theta_omega, scenario.chain.energy(theta.t - 1, theta.l)));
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
                    n, args.fip_max_users));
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
                    g2_refused));
  if (learned) {
    const NashConvPoint* last = learned->nashconv.empty() ? nullptr : &learned->nashconv.back();
    const ReportedNashConv final_nc =
        last ? reported_nashconv(last->sum_over_users, last->mean_per_user) : ReportedNashConv{};
    figure("nashconv", "NashConv of FP + MDP against iteration",
           fmt::format(
               "NashConv per user (the mean over users of what a best response would gain; the sum over users "
               "is in learn/nashconv.csv too) of the averaged policy π^(k+1) "
               "after k iterations of fictitious play with MDP best responses ({} variant, seed {}, checkpoints {}); "
               "log scales, iteration 0 is the uniform start. {} From learn/nashconv.csv.",
               to_string(learned->variant), fip_seed, learned->schedule,
               last ? fmt::format("Best responses: {}; final NashConv {:.6g} per user ({:.6g} summed over users) "
                                  "at iteration {}.",
                                  last->method, final_nc.mean_per_user, final_nc.sum_over_users, last->iteration)
                    : std::string("NashConv was not computed.")));
    if (has_storage_profile(*game)) {
      // The cost of losses over the day, per class, for the caption.
      const std::vector<StorageProfileRow> rows = storage_profile(*game, learned->policy, *learned_values);
      std::vector<double> lost(game->classes(), 0.0), value(game->classes(), 0.0);
      for (const StorageProfileRow& r : rows)
        lost[r.class_index] += r.probability * r.lost, value[r.class_index] += r.probability * r.loss_value;
      std::string totals;
      for (std::size_t i = 0; i < game->classes(); ++i)
        if (game->bmax(i) > 0)
          totals += fmt::format("{}class {}: {:.4g} units worth {:.4g}", totals.empty() ? "" : "; ", i + 1, lost[i],
                                value[i]);
      figure("storage_profile", "Batteries under the learned policy: state of charge, flows and losses",
             fmt::format("For each class with a battery or own generation (the first {} classes), a member's expected "
                         "state of charge at the start of each stage (bold: over the renewable levels; thin: given "
                         "each level), the expected charge and discharge (bars), own generation and the expected "
                         "renewable energy; right, the expected energy lost to conversion and standing losses per "
                         "stage, what it would cost at the stage's expected price, and the storage costs paid. "
                         "Expected losses per member over the horizon: {}. From learn/storage_profile.csv.",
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
    const std::string states = action_states(*game, *learned);
    if (!states.empty()) plot_args.insert(plot_args.end(), {"--action-states", states});
  }
  std::string list;
  for (const std::string& name : names) list += (list.empty() ? "" : ",") + name;
  plot_args.insert(plot_args.end(), {"--figures", list, "--theta-stage", fmt::format("{},{}", theta.t, theta_omega)});
  run_plotter(args.python, script, plot_args);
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
    if (has_storage_profile(*game))
      page.files.push_back({"learn/storage_profile.csv",
                            "per class with a battery or own generation, stage and level: expected state of charge, "
                            "charge, discharge, losses, curtailment, storage costs and the value of the losses"});
  }
  write_file_atomically(dir / "index.html", report_html(page));
  fmt::print("report: {} ({} figures)\n", (dir / "index.html").string(), page.figures.size());
}

}  // namespace

void add_report_command(CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd =
      app.add_subcommand("report", "Solve a scenario, draw its figures and write a self-contained HTML report");
  cmd->add_option("FILE", args->file, "Scenario file (TOML)")->required();
  cmd->add_option("--out", args->out, "Directory for the report: index.html, figures/, solve/, fip/, price/, learn/")
      ->required();
  cmd->add_option(
      "--seed", args->seed,
      "Seed of FIP's random initial profile and of FP + MDP's sampled episodes (default: the scenario's, else 1)");
  cmd->add_option(
      "--fip-max-users", args->fip_max_users,
      fmt::format("Run FIP for the convergence figure only up to this many users (default {})", kFipMaxUsers));
  cmd->add_option(
      "--learn-iterations", args->learn_iterations,
      fmt::format("FP + MDP iterations for a scenario with storage or a utility table (default {})", kLearnIterations));
  cmd->add_option(
      "--theta-stage", args->theta_stage,
      "Stage game T,OMEGA of the theta-against-demand figure, e.g. 1,0 (default: stage 1, level nearest 0)");
  cmd->add_option("--plotter", args->plotter,
                  "The plotting script (default: python/smg_plots.py of smg's source tree)");
  cmd->add_option("--python", args->python, "Python 3 with matplotlib that runs it (default /usr/bin/python3)");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr");
  cmd->callback([args] { run_report(*args); });
}

}  // namespace smg::cli
