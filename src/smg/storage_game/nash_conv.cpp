#include "smg/storage_game/nash_conv.hpp"

#include <algorithm>
#include <chrono>
#include <numeric>
#include <span>
#include <tuple>

#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/evaluation.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/storage_game/mdp_best_response.hpp"
#include "smg/storage_game/path_tree_evaluation.hpp"
#include "smg/util/error.hpp"
#include "smg/util/parallel_for.hpp"
#include "smg/util/process_group.hpp"

namespace smg {
namespace {

// Σ over users of the gains, each class (or pattern) j weighted by its members.
template <class Weight>
void set_gains(NashConvResult& r, const std::vector<double>& best, const std::vector<double>& values, std::size_t users,
               Weight weight) {
  double sum = 0;
  for (std::size_t j = 0; j < values.size(); ++j) sum += weight(j) * (best[j] - values[j]);
  r.sum_over_users = sum;
  r.mean_per_user = sum / static_cast<double>(users);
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
    SMG_CHECK(!game.is_window(), "the history-tree NashConv needs the whole game");
    PathTreeResult tree = evaluate_path_tree(game, policy, true, options.node_limit);
    r.values = std::move(tree.evaluation.values);
    r.best_response_values = std::move(tree.best_response_values);
    r.certificate = true;
  } else {
    const LatticePass pass = lattice_pass(game, policy);
    const std::size_t n = game.classes();
    const std::size_t S = static_cast<std::size_t>(pass.stage_games);
    std::vector<double> beliefs(n * S);
    for (std::size_t i = 0; i < n; ++i)
      for (int s = 0; s < pass.stage_games; ++s) beliefs[i * S + static_cast<std::size_t>(s)] = pass.others_mean(i, s);
    // The MDPs, the costly part, per process over its classes (one process: all of them).
    PurePolicy best;
    if (game.is_window()) {  // the window is this process's classes
      r.best_response_values = mdp_best_responses(game, beliefs, best, 0, n);
    } else {
      const ClassShards shards = process_shards(game);
      r.best_response_values = mdp_best_responses(game, beliefs, best, shards.first(processes().rank()),
                                                  shards.last(processes().rank()));
      share_blocks(processes(), shards, 1, r.best_response_values);
    }
    for (std::size_t i = 0; i < n; ++i) r.values.push_back(pass.value(game, i));
    r.certificate = demands_depend_only_on_stage(game, policy);
  }
  if (game.is_window()) {  // the sum over classes continued from the processes before, in class order
    double sum = 0;
    in_rank_order(processes(), std::span(&sum, 1), [&](std::span<double> x) {
      for (std::size_t j = 0; j < r.values.size(); ++j) x[0] += game.weight(j) * (r.best_response_values[j] - r.values[j]);
    });
    r.sum_over_users = sum;
    r.mean_per_user = sum / static_cast<double>(game.whole_users());
  } else {
    set_gains(r, r.best_response_values, r.values, game.users(), [&](std::size_t i) { return game.weight(i); });
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

ReportedNashConv reported_nashconv(double sum_over_users, double mean_per_user) {
  auto rounding = [](double x) { return x > -1e-12 && x <= 0; };  // also turns −0 into 0
  if (rounding(mean_per_user)) return {0.0, 0.0};
  return {rounding(sum_over_users) ? 0.0 : sum_over_users, mean_per_user};
}

NashConvResult lifted_policy_nashconv(const StorageGame& game, const Population& users,
                                      const DemandGameSolution& solution, bool per_user) {
  const auto start = std::chrono::steady_clock::now();
  require_liftable(users, game.chain());
  const std::size_t n = game.users();
  const int T = game.stages(), L = game.levels();
  const std::size_t S = static_cast<std::size_t>(T * L);
  SMG_CHECK(solution.has_profiles() && solution.users == n && users.size() == n,
            "lifting needs the per-user demands of {} users", n);
  const std::vector<double> reach = game.chain().reach_probabilities();
  const DemandProfile& d = solution.demands;
  // Totals D*(t, e); each user's belief is D* − d*_u, exact because demands are pure in (t, e).
  // A hash of every user's demands over the stage games, in stage-major (memory) order.
  std::vector<double> total(S, 0.0);
  std::vector<std::uint64_t> hash(n, 0);
  for (std::size_t s = 0; s < S; ++s)
    for (std::size_t u = 0; u < n; ++u) {
      const std::int32_t x = d(s, u);
      total[s] += x;
      hash[u] = (hash[u] ^ static_cast<std::uint32_t>(x)) * 0x100000001b3ULL + 0x9e3779b97f4a7c15ULL;
    }
  // Patterns: users of one class with the same demands at every (t, e) have the same gain.
  const std::vector<std::uint32_t> of = game.user_classes();
  std::vector<std::uint32_t> order(n);
  for (std::size_t u = 0; u < n; ++u) order[u] = static_cast<std::uint32_t>(u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t x, std::uint32_t y) {
    return std::tie(of[x], hash[x], x) < std::tie(of[y], hash[y], y);
  });
  auto same_demands = [&](std::size_t x, std::size_t y) {
    for (std::size_t s = 0; s < S; ++s)
      if (d(s, x) != d(s, y)) return false;
    return true;
  };
  std::vector<std::size_t> representative;  // first user of each pattern
  std::vector<std::int64_t> members;
  std::vector<std::uint32_t> pattern(per_user ? n : 0);
  for (std::size_t j = 0; j < n;) {
    std::size_t end = j;  // users [j, end) share class and hash
    while (end < n && of[order[end]] == of[order[j]] && hash[order[end]] == hash[order[j]]) ++end;
    const std::size_t first_pattern = representative.size();
    for (std::size_t k = j; k < end; ++k) {
      std::size_t p = first_pattern;
      while (p < representative.size() && !same_demands(representative[p], order[k])) ++p;  // collisions
      if (p == representative.size()) representative.push_back(order[k]), members.push_back(0);
      ++members[p];
      if (per_user) pattern[order[k]] = static_cast<std::uint32_t>(p);
    }
    j = end;
  }
  const std::size_t patterns = representative.size();
  NashConvResult r;
  r.method = BestResponseClass::MarkovMdp;
  r.certificate = true;
  std::vector<double> values(patterns, 0.0), best_values(patterns, 0.0);
  const auto count = static_cast<std::int64_t>(patterns);
  struct Scratch {
    MdpWorkspace work;
    std::vector<double> belief;
    std::vector<std::int32_t> actions;
  };
  parallel_for_with<Scratch>(
      0, count, count >= kParallelUsers, Schedule::Static, [&](Scratch& scratch, std::int64_t pp) {
        auto& [work, belief, actions] = scratch;
        const auto p = static_cast<std::size_t>(pp);
        const std::size_t u = representative[p], i = of[u];
        belief.resize(S);
        for (std::size_t s = 0; s < S; ++s) belief[s] = total[s] - d(s, u);
        actions.resize(S * static_cast<std::size_t>(game.storage_levels(i)));
        best_values[p] = mdp_best_response(game, i, belief.data(), actions.data(), work);
        // The lifted policy empties the battery at t = 1 and keeps it empty: c¹ = d*¹ + b¹ + ĝ¹,
        // then c = d* + ĝ, at no storage cost (require_liftable: b¹ > 0 only for ideal storage;
        // own generation beyond whole units only without a battery, where it is curtailed).
        double v = 0;
        for (int t = 0; t < T; ++t)
          for (int l = 0; l < L; ++l) {
            const std::size_t s = static_cast<std::size_t>(t * L + l);
            if (reach[s] <= 0) continue;
            const std::int32_t x = d(s, u);
            const std::int32_t b = t == 0 ? game.initial_storage(i) : 0;
            const std::int32_t c = x + b + whole_units(game.own_generation(i, t, l));
            v += reach[s] * (game.utility(i, c) - (game.slope(t, l) * (x + belief[s]) + game.intercept(t, l)) * x);
          }
        values[p] = v;
      });
  set_gains(r, best_values, values, n, [&](std::size_t p) { return static_cast<double>(members[p]); });
  if (per_user)
    for (std::size_t u = 0; u < n; ++u) {
      r.values.push_back(values[pattern[u]]);
      r.best_response_values.push_back(best_values[pattern[u]]);
    }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

}  // namespace smg
