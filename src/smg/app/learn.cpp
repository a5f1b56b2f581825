#include "smg/app/learn.hpp"

#include <algorithm>

#include "smg/model/error.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"

namespace smg::app {

void LearnSettings::validate() const {
  if (iterations < 1)
    throw SettingsError("iterations", fmt::format("value {} is not allowed, must be ≥ 1", iterations));
  (void)parse_fictitious_play_variant(variant, "variant");
  if (nashconv != "none") (void)parse_best_response_class(nashconv, "nashconv");
  if (checkpoint_every < -1)
    throw SettingsError("checkpoint_every",
                        fmt::format("value {} is not allowed, must be ≥ 1 (every k iterations), 0 (log-spaced) or -1 "
                                    "(automatic)",
                                    checkpoint_every));
  if (max_samples != 0 && max_samples < kMonteCarloBatch)
    throw SettingsError("max_samples", fmt::format("value {} is not allowed, must be 0 (K paths, the learning's cost) "
                                                   "or ≥ {}",
                                                   max_samples, kMonteCarloBatch));
  evaluation_options(1).validate();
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
  o.checkpoint_every = checkpoint_every;
  o.nashconv = nashconv != "none";
  if (o.nashconv) o.nashconv_options.best_response = parse_best_response_class(nashconv, "nashconv");
  o.nashconv_options.node_limit = node_limit;
  o.policy_step_exponent = policy_step_exponent;
  o.belief_step_exponent = belief_step_exponent;
  return o;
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
  ProfileEvaluation evaluation = evaluate_profile(game, learning.policy, settings.evaluation_options(options.seed));
  return {std::move(game), std::move(learning), std::move(evaluation), options.seed};
}

}  // namespace smg::app
