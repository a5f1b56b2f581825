#include "smg/storage_game/evaluation.hpp"

#include <cmath>
#include <cstdint>
#include <span>

#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/monte_carlo_evaluation.hpp"
#include "smg/storage_game/path_tree_evaluation.hpp"
#include "smg/util/error.hpp"
#include "smg/util/process_group.hpp"

namespace smg {

EvaluationMethod parse_evaluation_method(const std::string& name, const std::string& option) {
  return kEvaluationMethods.parse(name, option);
}

std::string to_string(EvaluationMethod method) { return std::string(kEvaluationMethods.name(method)); }

namespace {

bool window_demands_depend_only_on_stage(const StorageGame& game, const Policy& policy) {
  std::vector<double> first, other;
  for (std::size_t i = 0; i < game.classes(); ++i) {
    const int width = game.dmax(i) - game.dmin(i) + 1;
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l)
        for (int b = 0; b < game.storage_levels(i); ++b) {
          std::vector<double>& marginal = b == 0 ? first : other;
          marginal.assign(static_cast<std::size_t>(width), 0.0);
          const double* pi = policy.probability.data() + game.probability_index(i, t, l, b);
          const std::int32_t* demand = game.demands(i, t, l, b);
          for (int k = 0; k < game.action_count(i, t, l, b); ++k)
            marginal[static_cast<std::size_t>(demand[k] - game.dmin(i))] += pi[k];
          if (b > 0)
            for (int d = 0; d < width; ++d)
              if (std::abs(first[static_cast<std::size_t>(d)] - other[static_cast<std::size_t>(d)]) > 1e-12)
                return false;
        }
  }
  return true;
}

}  // namespace

bool demands_depend_only_on_stage(const StorageGame& game, const Policy& policy) {
  const bool mine = window_demands_depend_only_on_stage(game, policy);
  if (!game.is_window()) return mine;
  std::int64_t broken = mine ? 0 : 1;  // any window's: every process's answer
  processes().max(std::span(&broken, 1));
  return broken == 0;
}

void share_class_evaluation(const ProcessGroup& group, const ClassShards& shards, ProfileEvaluation& e) {
  SMG_CHECK_EQ(shards.parts(), group.size());
  std::vector<std::size_t> counts;
  for (int r = 0; r < group.size(); ++r) counts.push_back(shards.last(r) - shards.first(r));
  const std::size_t n = shards.bounds.back();
  const bool estimated = e.method == EvaluationMethod::MonteCarlo;  // the standard errors (on every process)
  for (std::vector<double>* per_class : {&e.values, &e.value_standard_errors, &e.bills, &e.bill_standard_errors}) {
    if (!estimated && (per_class == &e.value_standard_errors || per_class == &e.bill_standard_errors)) continue;
    std::vector<double> all(n);
    group.all_gather(*per_class, counts, all);
    *per_class = std::move(all);
  }
}

void EvaluationOptions::validate() const {
  if (node_limit < 1) throw SettingsError("node_limit", "value 0 is not allowed, must be ≥ 1");
  if (samples != 0 && samples < 2)
    throw SettingsError("samples", fmt::format("value {} is not allowed, must be 0 (chosen for `relative_error`) or "
                                               "≥ 2 paths",
                                               samples));
  if (!(relative_error > 0 && relative_error < 1))
    throw SettingsError("relative_error",
                        fmt::format("value {} is not allowed, must be in (0, 1), e.g. 0.001", relative_error));
  if (max_samples < kMonteCarloBatch)
    throw SettingsError("max_samples",
                        fmt::format("value {} is not allowed, must be ≥ {}", max_samples, kMonteCarloBatch));
}

ProfileEvaluation evaluate_profile(const StorageGame& game, const Policy& policy, const EvaluationOptions& options) {
  options.validate();
  switch (options.method) {
    case EvaluationMethod::Lattice:
      if (!demands_depend_only_on_stage(game, policy))
        throw SettingsError(
            "method",
            "the lattice is exact only when every class's demand at (t, e) does not depend on its storage "
            "level, which this policy breaks; use tree, montecarlo or auto");
      return evaluate_lattice(game, policy);
    case EvaluationMethod::PathTree:
      SMG_CHECK(!game.is_window(), "the path tree evaluates whole games only");
      return evaluate_path_tree(game, policy, false, options.node_limit).evaluation;
    case EvaluationMethod::MonteCarlo:
      return evaluate_monte_carlo(game, policy, options);
    case EvaluationMethod::Auto:
      break;
  }
  if (demands_depend_only_on_stage(game, policy)) return evaluate_lattice(game, policy);
  if (game.tree_nodes(options.node_limit + 1) <= options.node_limit) {
    SMG_CHECK(!game.is_window(), "the path tree evaluates whole games only");
    return evaluate_path_tree(game, policy, false, options.node_limit).evaluation;
  }
  return evaluate_monte_carlo(game, policy, options);
}

}  // namespace smg
