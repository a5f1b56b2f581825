#include "smg/app/evaluate.hpp"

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
