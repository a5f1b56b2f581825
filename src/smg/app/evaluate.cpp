#include "smg/app/evaluate.hpp"

#include "smg/demand_game/demand_game_solver.hpp"
#include "smg/util/error.hpp"

namespace smg::app {

void EvaluateSettings::validate() const {
  (void)parse_evaluation_method(method, "method");
  if (nashconv != "none") (void)parse_best_response_class(nashconv, "nashconv");
  options().validate();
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
  EvaluateResult result{evaluate_profile(game, policy, options), std::nullopt, options, std::nullopt};
  if (settings.nashconv != "none") {
    NashConvOptions nc;
    nc.best_response = parse_best_response_class(settings.nashconv, "nashconv");
    nc.node_limit = settings.node_limit;
    result.nashconv = nash_conv(game, policy, nc);
    result.nashconv_options = nc;
  }
  return result;
}

}  // namespace smg::app
