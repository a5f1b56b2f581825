#include "smg/app/evaluate.hpp"

#include "smg/model/error.hpp"

namespace smg::app {

void EvaluateSettings::validate() const {
  (void)parse_evaluation_method(method, "method");
  if (nashconv != "none") (void)parse_best_response_class(nashconv, "nashconv");
  if (node_limit < 1) throw SettingsError("node_limit", "value 0 is not allowed, must be ≥ 1");
  if (samples < 2) throw SettingsError("samples", fmt::format("value {} is not allowed, must be ≥ 2", samples));
}

EvaluateResult evaluate(const StorageGame& game, const Policy& policy, const EvaluateSettings& settings) {
  settings.validate();
  EvaluationOptions options;
  options.method = parse_evaluation_method(settings.method, "method");
  options.node_limit = settings.node_limit;
  options.samples = settings.samples;
  options.seed = settings.seed;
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
