#include "smg/app/learn.hpp"

#include "smg/model/error.hpp"

namespace smg::app {

void LearnSettings::validate() const {
  if (iterations < 1)
    throw SettingsError("iterations", fmt::format("value {} is not allowed, must be ≥ 1", iterations));
  (void)parse_fictitious_play_variant(variant, "variant");
  (void)parse_fictitious_play_averaging(averaging, "averaging");
  if (nashconv != "none") (void)parse_best_response_class(nashconv, "nashconv");
  if (checkpoint_every < -1)
    throw SettingsError("checkpoint_every",
                        fmt::format("value {} is not allowed, must be ≥ 1 (every k iterations), 0 (log-spaced) or -1 "
                                    "(automatic)",
                                    checkpoint_every));
  if (node_limit < 1) throw SettingsError("node_limit", "value 0 is not allowed, must be ≥ 1");
  if (samples < 2) throw SettingsError("samples", fmt::format("value {} is not allowed, must be ≥ 2", samples));
  for (const auto& [field, rho] : {std::pair{"policy_step_exponent", policy_step_exponent},
                                   std::pair{"belief_step_exponent", belief_step_exponent}})
    if (!(rho > 0.5 && rho <= 1))
      throw SettingsError(field, fmt::format("value {} is not allowed; steps k^−ρ need ρ in (0.5, 1] so that "
                                             "Σ steps = ∞ and Σ steps² < ∞",
                                             rho));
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
  return o;
}

EvaluationOptions LearnSettings::evaluation_options(const Scenario& scenario) const {
  EvaluationOptions e;
  e.node_limit = node_limit;
  e.samples = samples;
  e.seed = seed.value_or(scenario.solver.seed);
  return e;
}

LearnResult learn(const Scenario& scenario, const LearnSettings& settings, const ProgressCallback& progress) {
  // Everything is checked before any work.
  settings.validate();
  FictitiousPlayOptions options = settings.fictitious_play_options(scenario);
  StorageGame game(scenario);
  if (options.nashconv && options.nashconv_options.best_response == BestResponseClass::HistoryTree &&
      game.tree_nodes(settings.node_limit + 1) > settings.node_limit)
    throw SettingsError("nashconv", fmt::format("tree: the path tree has more than `node_limit` = {} nodes; raise the "
                                                "limit or use `nashconv=markov`",
                                                settings.node_limit));
  if (progress)
    options.progress = [&progress](std::size_t done, std::size_t total) {
      progress({"FP+MDP iteration", static_cast<std::int64_t>(done), static_cast<std::int64_t>(total), {}});
    };
  FictitiousPlayResult learning = fictitious_play(game, options);
  ProfileEvaluation evaluation = evaluate_profile(game, learning.policy, settings.evaluation_options(scenario));
  return {std::move(game), std::move(learning), std::move(evaluation), options.seed};
}

}  // namespace smg::app
