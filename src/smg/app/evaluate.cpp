#include "smg/app/evaluate.hpp"

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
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
  EvaluateResult result{evaluate_profile(game, policy, options), std::nullopt, options, std::nullopt, std::nullopt,
                        std::nullopt};
  if (settings.nashconv != "none") {
    NashConvOptions nc;
    nc.best_response = parse_best_response_class(settings.nashconv, "nashconv");
    nc.node_limit = settings.node_limit;
    result.nashconv = nash_conv(game, policy, nc);
    result.nashconv_options = nc;
  }
  if (bound) {
    result.bound = information_relaxation_bound(game, policy, *bound);
    result.bound_options = bound;
  }
  return result;
}

}  // namespace smg::app
