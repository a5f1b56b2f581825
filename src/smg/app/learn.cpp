#include "smg/app/learn.hpp"

#include "smg/app/evaluate.hpp"
#include "smg/app/solve.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/storage_game/policy_blocks.hpp"
#include "smg/storage_game/tracked_users.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/process_group.hpp"

namespace smg::app {
namespace {

/// Numbers (action probabilities × checkpoints) the candidates for the default tracking may
/// record: 32 MB.
constexpr std::size_t kTraceBudget = 4'000'000;
constexpr std::size_t kTrackedClassesMin = 4, kTrackedClassesMax = 8;

/// Robbins–Monro steps k^−ρ: Σ steps = ∞ and Σ steps² < ∞ need ρ in (1/2, 1].
const NumberRule kStepRule =
    NumberRule::in(0.5, 1, true, false).because("steps k^−ρ need ρ in (0.5, 1] so that Σ steps = ∞ and Σ steps² < ∞");

}  // namespace

const OptionTable<LearnSettings>& learn_options() {
  static const OptionTable<LearnSettings> table = [] {
    OptionTable<LearnSettings> t;
    t.add("iterations", SMG_OPTION(iterations), "FP iterations K", NumberRule::at_least(1))
        .add("seed", SMG_OPTION(seed), "Seed of the sampled episodes and of Monte Carlo evaluation", {}, {},
             "the scenario's [solver] seed, else 1")
        .add("algorithm", SMG_OPTION(algorithm), "The storage game's learning algorithm", {},
             choices_of(kStorageAlgorithms, {"fictitious play with MDP best responses (docs/model.md 4.6)",
                                             "online mirror descent on the MDPs' Q-values (Perolat et al. 2021)",
                                             "regret matching on the MDPs' Q-values, certified by the CCE gap of its "
                                             "empirical distribution of joint play, with `nashconv`'s best responses "
                                             "(docs/model.md 2.6, 4.9)"}))
        .add("variant", SMG_OPTION(variant), "What each iteration plays against", {},
             {{"sampled", "one sampled episode per iteration"}, {"expected", "the exact E[D_-i]"}})
        .add("averaging", SMG_OPTION(averaging), "How FP averages the best responses", {},
             {{"per-state", "per private state (docs/model.md 4.6)"},
              {"reach-weighted",
               "the mixture of whole strategies; with storage only this one plays as the beliefs assume"}})
        .add("checkpoint_every", SMG_OPTION(checkpoint_every), "NashConv every k iterations",
             NumberRule::at_least(1)
                 .meaning("every k iterations")
                 .or_value(0, "log-spaced")
                 .or_value(-1, "automatic: every iteration if the path tree has ≤ 10^4 nodes, else log-spaced"));
    add_evaluation_options(t);
    t.add("max_samples", SMG_OPTION(max_samples), "Cap of the chosen path count",
          NumberRule::at_least(static_cast<double>(kMonteCarloBatch))
              .or_value(0, fmt::format("K paths (the learning's cost), at least {}", kMonteCarloBatch)))
        .add("time_limit", SMG_OPTION(time_limit),
             "Stop at the first checkpoint after this many seconds of learning (the policy of that checkpoint)",
             NumberRule::above(0).or_value(0, "no limit"))
        .add("policy_step_exponent", SMG_OPTION(policy_step_exponent), "ρ in the policy step α_k = k^−ρ", kStepRule)
        .add("belief_step_exponent", SMG_OPTION(belief_step_exponent), "ρ in the belief step β_k = k^−ρ", kStepRule)
        .add("omd_learning_rate", SMG_OPTION(omd_learning_rate), "OMD's step η in y ← y + η·Q (algorithm omd)",
             NumberRule::above(0))
        .add("cce_averaging", SMG_OPTION(cce_averaging),
             "How cce weighs its iterations' profiles in the mixture the CCE gap certifies (algorithm cce)", {},
             choices_of(kCceAveragings, {"every profile alike, regret matching (the empirical distribution of play)",
                                         "profile k weighs k + 1, regret matching+ (the start fades like 1/k²)"}))
        .add("cce_band", SMG_OPTION(cce_band),
             "The band of U over the game's CCEs, by linear programs per stage game (algorithm cce, no storage)", {},
             {{"auto", fmt::format("on when no class has a battery, the scenario has leader costs and every stage "
                                   "game has at most {} joint actions",
                                   kCceBandAutoJointActions)},
              {"true", fmt::format("computed (up to {} joint actions per stage game), else an error",
                                   kCceBandMaxJointActions)},
              {"false", "not computed"}});
    add_bound_options(t);
    return t;
  }();
  return table;
}

void LearnSettings::validate() const {
  learn_options().validate(*this);
  evaluation_options(1).validate();
  if (track_users) {
    if (track_users->empty()) throw SettingsError("track_users", "is empty; give at least one user, e.g. 1,5");
    for (std::size_t k = 0; k < track_users->size(); ++k) {
      const std::size_t u = (*track_users)[k];
      if (u < 1) throw SettingsError("track_users", "user 0 does not exist; users are numbered from 1");
      if (std::find(track_users->begin(), track_users->begin() + static_cast<std::ptrdiff_t>(k), u) !=
          track_users->begin() + static_cast<std::ptrdiff_t>(k))
        throw SettingsError("track_users", fmt::format("user {} is given twice", u));
    }
  }
}

FictitiousPlayOptions LearnSettings::fictitious_play_options(const Scenario& scenario) const {
  FictitiousPlayOptions o;
  o.iterations = iterations;
  o.seed = seed.value_or(scenario.solver.seed);
  o.variant = parse_fictitious_play_variant(variant, "variant");
  o.averaging = parse_fictitious_play_averaging(averaging, "averaging");
  o.checkpoint_every = checkpoint_every;
  o.nashconv = nashconv != "none";
  if (o.nashconv) o.nashconv_options.best_response = parse_best_response_class(nashconv, "nashconv");
  o.nashconv_options.node_limit = node_limit;
  o.policy_step_exponent = policy_step_exponent;
  o.belief_step_exponent = belief_step_exponent;
  o.time_limit = time_limit;
  return o;
}

MirrorDescentOptions LearnSettings::mirror_descent_options() const {
  MirrorDescentOptions o;
  o.iterations = iterations;
  o.learning_rate = omd_learning_rate;
  o.checkpoint_every = checkpoint_every;
  o.nashconv = nashconv != "none";
  if (o.nashconv) o.nashconv_options.best_response = parse_best_response_class(nashconv, "nashconv");
  o.nashconv_options.node_limit = node_limit;
  return o;
}

NoRegretOptions LearnSettings::no_regret_options() const {
  NoRegretOptions o;
  o.iterations = iterations;
  o.averaging = kCceAveragings.parse(cce_averaging, "cce_averaging");
  o.checkpoint_every = checkpoint_every;
  o.cce_gap = nashconv != "none";
  if (o.cce_gap) o.cce_gap_options.best_response = parse_best_response_class(nashconv, "nashconv");
  o.cce_gap_options.node_limit = node_limit;
  return o;
}

StorageSolverOptions LearnSettings::storage_solver_options(const Scenario& scenario) const {
  return {kStorageAlgorithms.parse(algorithm, "algorithm"), fictitious_play_options(scenario), mirror_descent_options(),
          no_regret_options()};
}

EvaluationOptions LearnSettings::evaluation_options(std::uint64_t resolved_seed) const {
  EvaluationOptions e;
  e.node_limit = node_limit;
  e.samples = samples;
  e.relative_error = relative_error;
  e.max_samples = max_samples != 0 ? max_samples : std::max(iterations, kMonteCarloBatch);
  e.seed = resolved_seed;
  return e;
}

namespace {

/// Whether the CCE band is computed: "false" never, "auto" when it can be, "true" when it can be,
/// else a SettingsError naming cce_band and what stands in the way.
bool wants_cce_band(const LearnSettings& settings, StorageAlgorithm algorithm, const StorageGame& game) {
  if (settings.cce_band == "false") return false;
  const bool asked = settings.cce_band == "true";
  if (algorithm != StorageAlgorithm::NoRegret) {
    if (asked)
      throw SettingsError("cce_band", fmt::format("true needs algorithm = cce (the band is over CCEs), not {}",
                                                  settings.algorithm));
    return false;
  }
  for (std::size_t i = 0; i < game.classes(); ++i)
    if (game.bmax(i) != 0) {
      if (asked)
        throw SettingsError("cce_band", fmt::format("true needs a game without storage, but class {} has a battery "
                                                    "(bmax = {}); the band is over the stage games' CCEs",
                                                    i + 1, game.bmax(i)));
      return false;
    }
  if (!game.leader()) {
    if (asked) throw SettingsError("cce_band", "true needs the scenario's [leader] costs; the band is a band of the leader's payoff U");
    return false;
  }
  const double joints = largest_stage_joint_actions(game);
  if (joints > static_cast<double>(kCceBandMaxJointActions)) {
    if (asked)
      throw SettingsError("cce_band",
                          fmt::format("true: a stage game has {} joint actions, above the limit {} the linear programs "
                                      "enumerate",
                                      std::isinf(joints) ? std::string("more than 1e308") : fmt::format("{:.6g}", joints),
                                      kCceBandMaxJointActions));
    return false;
  }
  return asked || joints <= static_cast<double>(kCceBandAutoJointActions);
}

/// Whether each process of a run of several keeps only its classes (docs/parallel.md, "What each
/// process holds"): fp and omd, when nothing after the learning needs every class on every
/// process: NashConv by the Markov MDP or none (the history tree only evaluates small games, which
/// every process may hold whole), an evaluation by the lattice or Monte Carlo (not the path tree),
/// with or without the information-relaxation bound (on each process's window, summed in class order).
bool keeps_shards(const LearnSettings& settings, StorageAlgorithm algorithm, const StorageGame& game) {
  if (processes().size() == 1 || algorithm == StorageAlgorithm::NoRegret || settings.nashconv == "tree") return false;
  return game.tree_nodes(settings.node_limit + 1) > settings.node_limit;
}

/// After a sharded learning: the evaluation of the processes' windows together. Each process keeps
/// its classes' policy and beliefs (the writers read them from it block by block,
/// storage_game/policy_blocks.hpp); rank 0 also receives the first classes the tables print, when
/// it holds fewer of them.
ProfileEvaluation evaluate_shards(const StorageGame& game, StorageLearning& learning,
                                  const EvaluationOptions& options) {
  const ClassShards shards = process_shards(game);
  ProfileEvaluation evaluation =
      evaluate_profile(game.window(learning.first_class, learning.last_class), learning.policy, options);
  share_class_evaluation(processes(), shards, evaluation);
  const std::size_t head = std::min(game.classes(), kLearningTableClasses);
  if (shards.last(0) < head) {
    // The head's probabilities laid out as the whole policy's first entries, each class's from its process.
    std::vector<double> probability(game.probabilities_of(0, head), 0.0);
    std::vector<ClassEntries> entries;
    for (std::size_t i = 0; i < head; ++i)
      entries.push_back({i, game.probability_index(i, 0, 0, 0), game.class_probabilities(i)});
    const std::size_t first = std::min(learning.first_class, head), last = std::min(learning.last_class, head);
    std::copy_n(learning.policy.probability.begin(), game.probabilities_of(first, last),
                probability.begin() + static_cast<std::ptrdiff_t>(game.probabilities_of(0, first)));
    share_entries(processes(), shards, entries, probability);
    if (processes().root()) learning.policy.probability = std::move(probability);
  }
  return evaluation;
}

}  // namespace

LearnResult learn(const Scenario& scenario, const LearnSettings& settings, const ProgressCallback& progress) {
  // Everything is checked before any work.
  settings.validate();
  StorageSolverOptions solver_options = settings.storage_solver_options(scenario);
  FictitiousPlayOptions& options = solver_options.fictitious_play;
  require_storage_game_rule(scenario);
  const StorageGame game = storage_game(scenario);  // its limits name the [[users]] group and line
  const std::optional<RelaxationBoundOptions> bound = relaxation_bound_options(settings, options.seed);
  if (bound) {
    // Regret matching walks every iteration's profile along the bound's paths (its CCE gap's
    // bound, MixtureRelaxation); the others bound the final policy's NashConv once.
    const bool mixture = solver_options.algorithm == StorageAlgorithm::NoRegret;
    require_bound_work(game, *bound, mixture ? solver_options.no_regret.iterations + 1 : 1);
    if (mixture) solver_options.no_regret.cce_gap_bound = bound;
  }
  const bool band = wants_cce_band(settings, solver_options.algorithm, game);
  const bool shard = keeps_shards(settings, solver_options.algorithm, game);
  options.shard = shard;
  solver_options.mirror_descent.shard = shard;
  if (shard && processes().root()) {  // rank 0 receives the others' policy block by block to write it
    std::size_t block = std::min(game.probabilities(), PolicyBlocks::kRound);  // or one class, if larger
    for (std::size_t i = 0; i < game.classes(); ++i) block = std::max(block, game.class_probabilities(i));
    require_memory(static_cast<long double>(block) * sizeof(double),
                   "one block of the other processes' policy on process 0, received to write it", "users",
                   "reduce the distinct users (classes), their storage levels or D and C");
  }
  if (options.nashconv && options.nashconv_options.best_response == BestResponseClass::HistoryTree &&
      game.tree_nodes(settings.node_limit + 1) > settings.node_limit)
    throw SettingsError("nashconv", fmt::format("tree: the path tree has more than `node_limit` = {} nodes; raise the "
                                                "limit or use `nashconv=markov`",
                                                settings.node_limit));
  std::vector<std::size_t> classes;  // tracked, 0-based
  if (settings.track_users) {
    const std::vector<std::uint32_t> class_of = game.user_classes();
    for (std::size_t u : *settings.track_users) {
      if (u > game.users())
        throw SettingsError("track_users",
                            fmt::format("user {} does not exist; the scenario has {} users", u, game.users()));
      classes.push_back(class_of[u - 1]);
    }
    std::sort(classes.begin(), classes.end());
    classes.erase(std::unique(classes.begin(), classes.end()), classes.end());
  } else {
    // The count, not the checkpoints: they are allocated by the solver after its memory estimate.
    const auto checkpoints = static_cast<std::size_t>(make_storage_solver(solver_options)->checkpoint_count(game));
    classes = candidate_classes(game, scenario.users, checkpoints, kTraceBudget);
  }
  options.tracked = tracked_states(game, classes);
  solver_options.mirror_descent.tracked = options.tracked;
  solver_options.no_regret.tracked = options.tracked;
  StorageCallbacks callbacks;
  callbacks.journal = &settings.journal;
  if (progress) {
    const char* what = solver_options.algorithm == StorageAlgorithm::MirrorDescent ? "OMD iteration"
                       : solver_options.algorithm == StorageAlgorithm::NoRegret    ? "RM+MDP iteration"
                                                                                   : "FP+MDP iteration";
    callbacks.progress = [&progress, what](std::size_t done, std::size_t total) {
      progress({what, static_cast<std::int64_t>(done), static_cast<std::int64_t>(total), {}});
    };
  }
  StorageLearning learning = make_storage_solver(solver_options)->learn(game, {}, callbacks);
  std::optional<RelaxationBound> final_bound;
  if (learning.sharded && bound) {  // on each process's window, before rank 0's policy takes the table's head
    final_bound =
        information_relaxation_bound(game.window(learning.first_class, learning.last_class), learning.policy, *bound);
    share_class_bound(processes(), process_shards(game), *final_bound);
  }
  const EvaluationOptions evaluation_options = settings.evaluation_options(options.seed);
  std::optional<ProfileEvaluation> shared_evaluation;
  if (learning.sharded) shared_evaluation = evaluate_shards(game, learning, evaluation_options);
  if (!settings.track_users) {
    const std::vector<std::size_t> storage = storage_classes(game, scenario.users);
    const std::size_t count =
        std::clamp(*std::max_element(storage.begin(), storage.end()) + 1, kTrackedClassesMin, kTrackedClassesMax);
    classes = most_changed_classes(game, scenario.users,
                                   learning.sharded
                                       ? shared_policy_changes(processes(), process_shards(game), game, learning)
                                       : policy_changes(game, learning),
                                   count);
    keep_traces(learning, classes);
  }
  ProfileEvaluation evaluation = shared_evaluation ? std::move(*shared_evaluation)
                                                  : evaluate_profile(game, learning.policy, evaluation_options);
  const std::uint64_t seed = options.seed;
  std::optional<std::vector<std::size_t>> given = settings.track_users;
  if (given) std::sort(given->begin(), given->end());
  if (learning.cce_gap_bound)
    final_bound = std::exchange(learning.cce_gap_bound, std::nullopt);
  else if (bound && !learning.sharded)
    final_bound = information_relaxation_bound(game, learning.policy, *bound);
  std::optional<GameCceBand> cce_band;
  if (band) cce_band = game_cce_band(game);
  return {std::move(game),
          solver_options.algorithm,
          std::move(learning),
          std::move(evaluation),
          seed,
          std::move(options),
          std::move(solver_options.mirror_descent),
          std::move(solver_options.no_regret),
          evaluation_options,
          std::move(classes),
          std::move(given),
          std::move(final_bound),
          bound,
          std::move(cce_band)};
}

}  // namespace smg::app
