#include "smg/storage_game/nash_conv.hpp"

#include <chrono>
#include <numeric>

#include "smg/model/error.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/mdp_best_response.hpp"
#include "smg/storage_game/path_tree_evaluation.hpp"
#include "smg/util/parallel.hpp"

namespace smg {
namespace {

double mean_gain(const std::vector<double>& best, const std::vector<double>& values) {
  double sum = 0;
  for (std::size_t i = 0; i < values.size(); ++i) sum += best[i] - values[i];
  return sum / static_cast<double>(values.size());
}

}  // namespace

BestResponseClass parse_best_response_class(const std::string& name, const std::string& option) {
  if (name == "auto") return BestResponseClass::Auto;
  if (name == "tree") return BestResponseClass::HistoryTree;
  if (name == "markov") return BestResponseClass::MarkovMdp;
  throw SettingsError(option, fmt::format("\"{}\" is not known, must be auto, tree or markov", name));
}

std::string to_string(BestResponseClass c) {
  switch (c) {
    case BestResponseClass::Auto:
      return "auto";
    case BestResponseClass::HistoryTree:
      return "history tree";
    case BestResponseClass::MarkovMdp:
      return "markov MDP";
  }
  return "?";
}

std::string NashConvResult::method_name() const {
  return to_string(method) + (certificate ? " (exact)" : " (approximate)");
}

NashConvResult nash_conv(const StorageGame& game, const Policy& policy, const NashConvOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  BestResponseClass method = options.best_response;
  if (method == BestResponseClass::Auto)
    method = game.tree_nodes(options.node_limit + 1) <= options.node_limit ? BestResponseClass::HistoryTree
                                                                           : BestResponseClass::MarkovMdp;
  NashConvResult r;
  r.method = method;
  if (method == BestResponseClass::HistoryTree) {
    PathTreeResult tree = evaluate_path_tree(game, policy, true, options.node_limit);
    r.values = std::move(tree.evaluation.values);
    r.best_response_values = std::move(tree.best_response_values);
    r.certificate = true;
  } else {
    const LatticePass pass = lattice_pass(game, policy);
    const std::size_t n = game.users();
    const std::size_t S = static_cast<std::size_t>(pass.stage_games);
    std::vector<double> beliefs(n * S);
    for (std::size_t i = 0; i < n; ++i)
      for (int s = 0; s < pass.stage_games; ++s) beliefs[i * S + static_cast<std::size_t>(s)] = pass.others_mean(i, s);
    PurePolicy best;
    r.best_response_values = mdp_best_responses(game, beliefs, best);
    for (std::size_t i = 0; i < n; ++i) r.values.push_back(pass.value(game, i));
    r.certificate = demands_depend_only_on_stage(game, policy);
  }
  r.value = mean_gain(r.best_response_values, r.values);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

NashConvResult lifted_policy_nashconv(const StorageGame& game, const Population& users,
                                      const DemandGameSolution& solution) {
  const auto start = std::chrono::steady_clock::now();
  require_liftable(users);
  const std::size_t n = game.users();
  const int T = game.stages(), L = game.levels();
  const std::size_t S = static_cast<std::size_t>(T * L);
  SMG_CHECK(solution.has_profiles() && solution.users == n, "lifting needs the per-user demands of {} users", n);
  const std::vector<double> reach = game.chain().reach_probabilities();
  // Totals D*(t, e); each user's belief is D* − d*_i, exact because demands are pure in (t, e).
  std::vector<double> total(S, 0.0);
  for (std::size_t s = 0; s < S; ++s)
    for (std::size_t i = 0; i < n; ++i) total[s] += solution.demand(static_cast<int>(s), i);
  NashConvResult r;
  r.method = BestResponseClass::MarkovMdp;
  r.certificate = true;
  r.values.assign(n, 0.0);
  r.best_response_values.assign(n, 0.0);
  const auto count = static_cast<std::int64_t>(n);
  ParallelErrors errors;
#pragma omp parallel if (count >= kParallelUsers)
  {
    MdpWorkspace work;
    std::vector<double> belief;
    std::vector<std::int32_t> actions;
#pragma omp for schedule(static)
    for (std::int64_t ii = 0; ii < count; ++ii)
      errors.run([&] {
        const auto i = static_cast<std::size_t>(ii);
        belief.resize(S);
        for (std::size_t s = 0; s < S; ++s) belief[s] = total[s] - solution.demand(static_cast<int>(s), i);
        actions.resize(S * static_cast<std::size_t>(game.storage_levels(i)));
        r.best_response_values[i] = mdp_best_response(game, i, belief.data(), actions.data(), work);
        // The lifted policy keeps b at b¹ after consuming it at t = 1: c¹ = d*¹ + b¹, then c = d*.
        double v = 0;
        for (int t = 0; t < T; ++t)
          for (int l = 0; l < L; ++l) {
            const std::size_t s = static_cast<std::size_t>(t * L + l);
            if (reach[s] <= 0) continue;
            const std::int32_t d = solution.demand(static_cast<int>(s), i);
            const std::int32_t b = t == 0 ? game.initial_storage(i) : 0;
            v += reach[s] * (game.utility(i, d + b) - (game.slope(t, l) * (d + belief[s]) + game.intercept(t, l)) * d);
          }
        r.values[i] = v;
      });
  }
  errors.rethrow();
  r.value = mean_gain(r.best_response_values, r.values);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace smg
