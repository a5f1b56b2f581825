#include "smg/app/evaluate.hpp"

#include <algorithm>

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/util/process_group.hpp"
#include "smg/util/error.hpp"

namespace smg::app {

const OptionTable<EvaluateSettings>& evaluate_options() {
  static const OptionTable<EvaluateSettings> table = [] {
    OptionTable<EvaluateSettings> t;
    t.add("method", SMG_OPTION(method), "How the policy is evaluated", NumberRule{},
          choices_of(kEvaluationMethods, {"lattice if exact, else tree up to the node limit, else montecarlo",
                                          "exact when demands depend only on the stage game", "the exact path tree",
                                          "sampled paths with standard errors"}));
    add_evaluation_options(t);
    t.add("max_samples", SMG_OPTION(max_samples), "Cap of the chosen path count",
          NumberRule::at_least(static_cast<double>(kMonteCarloBatch)))
        .add("seed", SMG_OPTION(seed), "Monte Carlo seed (also of the bound's sampled paths)");
    add_bound_options(t);
    return t;
  }();
  return table;
}

void EvaluateSettings::validate() const {
  evaluate_options().validate(*this);
  options().validate();
}

std::optional<RelaxationBoundOptions> EvaluateSettings::bound_options() const {
  return relaxation_bound_options(*this, seed);
}

void require_bound_work(const StorageGame& game, const RelaxationBoundOptions& options, std::int64_t profiles) {
  const double work = static_cast<double>(options.samples) * game.stages() * static_cast<double>(game.classes()) *
                      static_cast<double>(profiles);
  if (work > kMaxSolveOperations)
    throw SettingsError(
        "bound_samples",
        fmt::format("value {} paths × {} stages × {} classes{} need about {:.2g} steps, more than the limit of {:.0e} "
                    "(about half an hour); use fewer paths{}",
                    options.samples, game.stages(), game.classes(),
                    profiles > 1 ? fmt::format(" × {} profiles of the mixture", profiles) : "", work,
                    kMaxSolveOperations, profiles > 1 ? " or fewer iterations" : ""));
}

EvaluationOptions EvaluateSettings::options() const {
  EvaluationOptions o;
  o.method = parse_evaluation_method(method, "method");
  o.node_limit = node_limit;
  o.samples = samples;
  o.relative_error = relative_error;
  o.max_samples = max_samples;
  o.seed = seed;
  return o;
}

EvaluationClasses evaluation_classes(const StorageGame& game, const EvaluateSettings& settings) {
  settings.validate();
  const EvaluationClasses whole{0, game.classes(), false};
  if (processes().size() == 1) return whole;
  const bool large_tree = game.tree_nodes(settings.node_limit + 1) > settings.node_limit;
  const EvaluationMethod method = parse_evaluation_method(settings.method, "method");
  const bool tree_evaluation =
      method == EvaluationMethod::PathTree || (method == EvaluationMethod::Auto && !large_tree);
  const bool tree_nashconv = settings.nashconv == "tree" || (settings.nashconv == "auto" && !large_tree);
  if (tree_evaluation || tree_nashconv) return whole;
  const ClassShards shards = process_shards(game);
  return {shards.first(processes().rank()), shards.last(processes().rank()), true};
}

EvaluateResult evaluate(const StorageGame& game, const Policy& policy, const EvaluateSettings& settings) {
  settings.validate();
  const EvaluationOptions options = settings.options();
  // Monte Carlo's work before it starts (issue 25.3: --samples 10^12 ran without an estimate):
  // a path takes a step per stage and class.
  if (options.method == EvaluationMethod::MonteCarlo || options.method == EvaluationMethod::Auto) {
    const char* field = settings.samples > 0 ? "samples" : "max_samples";
    const std::int64_t paths = settings.samples > 0 ? settings.samples : settings.max_samples;
    const double work = static_cast<double>(paths) * game.stages() * static_cast<double>(game.classes());
    if (work > kMaxSolveOperations)
      throw SettingsError(field, fmt::format("value {} paths × {} stages × {} classes need about {:.2g} steps, more "
                                             "than the limit of {:.0e} (about half an hour); use fewer paths",
                                             paths, game.stages(), game.classes(), work, kMaxSolveOperations));
  }
  const std::optional<RelaxationBoundOptions> bound = settings.bound_options();
  if (bound) require_bound_work(game, *bound);
  const EvaluationClasses classes = evaluation_classes(game, settings);
  std::optional<StorageGame> window;  // this process's classes of a sharded evaluation
  if (classes.sharded) {
    window = game.window(classes.first, classes.last);
    SMG_CHECK(policy.probability.size() == window->probabilities(), "a policy of {} numbers for classes [{}, {})",
              policy.probability.size(), classes.first, classes.last);
  }
  const StorageGame& evaluated = window ? *window : game;
  EvaluateResult result{evaluate_profile(evaluated, policy, options), std::nullopt, options, std::nullopt,
                        std::nullopt, std::nullopt};
  const ClassShards shards = classes.sharded ? process_shards(game) : ClassShards{};
  if (classes.sharded) share_class_evaluation(processes(), shards, result.evaluation);
  if (settings.nashconv != "none") {
    NashConvOptions nc;
    nc.best_response = parse_best_response_class(settings.nashconv, "nashconv");
    nc.node_limit = settings.node_limit;
    result.nashconv = nash_conv(evaluated, policy, nc);
    result.nashconv_options = nc;
    if (classes.sharded)  // every class's value and best response's value (the JSON's), from its process
      for (std::vector<double>* v : {&result.nashconv->values, &result.nashconv->best_response_values}) {
        std::vector<double> all(game.classes(), 0.0);
        std::copy(v->begin(), v->end(), all.begin() + static_cast<std::ptrdiff_t>(classes.first));
        share_blocks(processes(), shards, 1, all);
        *v = std::move(all);
      }
  }
  if (bound) {
    result.bound = information_relaxation_bound(evaluated, policy, *bound);
    if (classes.sharded) share_class_bound(processes(), shards, *result.bound);
    result.bound_options = bound;
  }
  return result;
}

}  // namespace smg::app
