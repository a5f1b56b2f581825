#include "smg/storage_game/path_tree_evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <limits>

#include "smg/storage_game/stage_kernel.hpp"
#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"

namespace smg {
namespace {

class TreeWalk {
 public:
  /// `add_others`: if set, every node's E[D_−i | path] per class, times `add_weight`, is added to it (node-major in
  /// depth-first order); `given_others`: if set, the best responses play against these instead
  /// of the policy's (the CCE gap, cce_gap.hpp).
  TreeWalk(const StorageGame& game, const Policy& policy, bool best_responses,
           std::vector<double>* add_others = nullptr, const std::vector<double>* given_others = nullptr,
           double add_weight = 1)
      : game_(game),
        policy_(policy),
        br_(best_responses),
        add_others_(add_others),
        given_others_(given_others),
        add_weight_(add_weight),
        n_(game.classes()),
        T_(game.stages()),
        L_(game.levels()) {
    const std::size_t entries = game.level_entries();
    mu_.assign(static_cast<std::size_t>(T_) + 1, std::vector<double>(entries, 0.0));
    moments_.resize(n_);
    values_.assign(n_, 0.0);
    bills_.assign(n_, 0.0);
    if (br_) {
      continuation_.assign(static_cast<std::size_t>(T_), std::vector<double>(entries, 0.0));
      to_go_.assign(static_cast<std::size_t>(T_), std::vector<double>(entries, 0.0));
      others_.assign(static_cast<std::size_t>(T_), std::vector<double>(n_, 0.0));
    }
    stage_mass_.assign(static_cast<std::size_t>(T_ * L_), 0.0);
    stage_demand_.assign(stage_mass_.size(), 0.0);
    stage_price_.assign(stage_mass_.size(), 0.0);
  }

  PathTreeResult run() {
    PathTreeResult r;
    std::vector<double> br_values(n_, 0.0);
    for (int l = 0; l < L_; ++l) {
      const double p = game_.chain().initial()[l];
      if (p <= 0) continue;
      std::fill(mu_[0].begin(), mu_[0].end(), 0.0);
      for (std::size_t i = 0; i < n_; ++i) mu_[0][game_.level_index(i, game_.initial_storage(i))] = 1;
      visit(0, l, p);
      if (br_)
        for (std::size_t i = 0; i < n_; ++i)
          br_values[i] += p * to_go_[0][game_.level_index(i, game_.initial_storage(i))];
    }
    ProfileEvaluation& e = r.evaluation;
    e.method = EvaluationMethod::PathTree;
    e.exact = true;
    e.values = values_;
    e.bills = bills_;
    if (game_.leader()) e.leader_payoff = leader_;
    e.sales = sales_;
    e.nodes = nodes_;
    for (int t = 0; t < T_; ++t)
      for (int l = 0; l < L_; ++l) {
        const std::size_t s = static_cast<std::size_t>(t * L_ + l);
        const double m = stage_mass_[s];
        e.stages.push_back({t, l, game_.energy(t, l), m, m > 0 ? stage_demand_[s] / m : 0.0,
                            m > 0 ? stage_price_[s] / m : game_.intercept(t, l)});
      }
    if (br_) r.best_response_values = std::move(br_values);
    return r;
  }

 private:
  // Node (e¹..e^t) ending at level l with probability p; mu_[t] holds each class's storage
  // distribution at stage t on this path. Leaves to_go_[t] = best value-to-go per (i, b).
  void visit(int t, int l, double p) {
    const std::size_t node = nodes_++;
    const double a = game_.slope(t, l), b = game_.intercept(t, l);
    std::vector<double>& next = mu_[static_cast<std::size_t>(t) + 1];
    std::fill(next.begin(), next.end(), 0.0);
    double total = 0, variance = 0;
    for (std::size_t i = 0; i < n_; ++i) {
      moments_[i] = {};
      const std::size_t base = game_.level_index(i, 0);
      detail::user_stage(game_, policy_, i, t, l, mu_[t].data() + base, next.data() + base, moments_[i]);
      const double w = game_.weight(i);  // the class's members are independent given the path
      total += w * moments_[i].demand;
      variance += w * (moments_[i].demand2 - moments_[i].demand * moments_[i].demand);
    }
    for (std::size_t i = 0; i < n_; ++i) {
      const double payment = detail::expected_payment(moments_[i], total - moments_[i].demand, a, b);
      values_[i] += p * (moments_[i].utility - payment);
      bills_[i] += p * payment;
    }
    const std::size_t s = static_cast<std::size_t>(t * L_ + l);
    stage_mass_[s] += p;
    stage_demand_[s] += p * total;
    stage_price_[s] += p * (a * total + b);
    detail::add_sales(sales_, p, total, variance, a, b, game_.energy(t, l));
    if (game_.leader())
      leader_ += p * expected_stage_leader_payoff(*game_.leader(), total, variance, a, b, game_.energy(t, l));

    // Others' mean demand at this node, kept for the best responses after the children
    // (which exist only with best responses).
    if (add_others_)
      for (std::size_t i = 0; i < n_; ++i) (*add_others_)[node * n_ + i] += add_weight_ * (total - moments_[i].demand);
    if (br_) {
      for (std::size_t i = 0; i < n_; ++i)
        others_[static_cast<std::size_t>(t)][i] =
            given_others_ ? (*given_others_)[node * n_ + i] : total - moments_[i].demand;
      std::fill(continuation_[t].begin(), continuation_[t].end(), 0.0);
    }
    if (t + 1 < T_)
      for (int to = 0; to < L_; ++to) {
        const double q = game_.chain().transition(t, l, to);
        if (q <= 0) continue;
        visit(t + 1, to, p * q);
        if (br_) {
          const std::vector<double>& child = to_go_[static_cast<std::size_t>(t) + 1];
          for (std::size_t j = 0; j < child.size(); ++j) continuation_[t][j] += q * child[j];
        }
      }
    if (!br_) return;
    // Backward induction: best value-to-go at (node, b) against E[D_−i | path].
    const std::vector<double>& others = others_[static_cast<std::size_t>(t)];
    for (std::size_t i = 0; i < n_; ++i) {
      const std::size_t base = game_.level_index(i, 0);
      const double* continuation = continuation_[t].data() + base;
      for (int lb = 0; lb < game_.storage_levels(i); ++lb) {
        double best = -std::numeric_limits<double>::infinity();
        for (int k = 0; k < game_.action_count(i, t, l, lb); ++k) {
          const StorageAction act = game_.action(i, t, l, lb, k);
          const double v = game_.utility(i, act.consumption) - game_.action_cost(i, t, l, lb, k) -
                           (a * (act.demand + others[i]) + b) * act.demand +
                           detail::expected_next(continuation, game_.transition(i, t, l, lb, k));
          best = std::max(best, v);
        }
        to_go_[t][base + static_cast<std::size_t>(lb)] = best;
      }
    }
  }

  const StorageGame& game_;
  const Policy& policy_;
  const bool br_;
  std::vector<double>* add_others_;
  const std::vector<double>* given_others_;
  const double add_weight_;
  const std::size_t n_;
  const int T_, L_;
  std::vector<std::vector<double>> mu_, continuation_, to_go_;  // per depth, flat over (class i, b)
  std::vector<std::vector<double>> others_;                     // per depth: E[D_−i | path] per class
  std::vector<detail::UserMoments> moments_;
  std::vector<double> values_, bills_, stage_mass_, stage_demand_, stage_price_;
  double leader_ = 0;
  SalesTotals sales_;
  std::uint64_t nodes_ = 0;
};

}  // namespace

namespace {

// The checks of a walk: the policy's shape, the node limit, the memory of the walk.
void require_walk(const StorageGame& game, const Policy& policy, bool best_responses, std::uint64_t node_limit) {
  SMG_CHECK(policy.probability.size() == game.probabilities(), "policy has {} probabilities, game {}",
            policy.probability.size(), game.probabilities());
  const std::uint64_t nodes =
      game.tree_nodes(node_limit == std::numeric_limits<std::uint64_t>::max() ? node_limit : node_limit + 1);
  if (nodes > node_limit)
    throw SettingsError(
        "node_limit",
        fmt::format("the tree of renewable paths has more than {} nodes (the node limit); raise the limit "
                    "or use Monte Carlo / the Markov MDP",
                    node_limit));
  // Per depth: the users' storage distributions, and with best responses two more of them
  // and the others' mean demands.
  const long double depths = static_cast<long double>(game.stages()) + 1;
  require_memory(depths * sizeof(double) *
                     (static_cast<long double>(game.level_entries()) * (best_responses ? 3 : 1) +
                      (best_responses ? static_cast<long double>(game.users()) : 0)),
                 fmt::format("the path-tree evaluation ({} depths × {} storage levels of all users)", game.stages() + 1,
                             game.level_entries()),
                 "users", "use Monte Carlo (--method montecarlo, --nashconv markov)");
}

// The per-node buffer of the CCE gap: nodes × classes entries.
void require_node_others(const StorageGame& game, std::vector<double>& others, std::uint64_t node_limit) {
  const std::uint64_t nodes = game.tree_nodes(node_limit);
  const std::size_t entries = static_cast<std::size_t>(nodes) * game.classes();
  if (others.size() == entries) return;
  SMG_CHECK(others.empty(), "{} per-node entries for {} nodes × {} classes", others.size(), nodes, game.classes());
  require_memory(static_cast<long double>(nodes) * game.classes() * sizeof(double),
                 fmt::format("the CCE gap's others' demand at {} tree nodes × {} classes", nodes, game.classes()),
                 "nashconv", "use the Markov MDP (--nashconv markov)");
  others.assign(entries, 0.0);
}

}  // namespace

PathTreeResult evaluate_path_tree(const StorageGame& game, const Policy& policy, bool best_responses,
                                  std::uint64_t node_limit) {
  require_walk(game, policy, best_responses, node_limit);
  const auto start = std::chrono::steady_clock::now();
  PathTreeResult r = TreeWalk(game, policy, best_responses).run();
  r.evaluation.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

PathTreeResult evaluate_path_tree_adding_others(const StorageGame& game, const Policy& policy, double weight,
                                                std::vector<double>& others, std::uint64_t node_limit) {
  require_walk(game, policy, false, node_limit);
  require_node_others(game, others, node_limit);
  const auto start = std::chrono::steady_clock::now();
  PathTreeResult r = TreeWalk(game, policy, false, &others, nullptr, weight).run();
  r.evaluation.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

std::vector<double> path_tree_best_responses(const StorageGame& game, const std::vector<double>& others,
                                             std::uint64_t node_limit) {
  const Policy any = Policy::uniform(game);  // the walk needs one; the best responses do not use it
  require_walk(game, any, true, node_limit);
  SMG_CHECK(others.size() == static_cast<std::size_t>(game.tree_nodes(node_limit)) * game.classes(),
            "{} per-node entries for {} classes", others.size(), game.classes());
  return TreeWalk(game, any, true, nullptr, &others).run().best_response_values;
}

}  // namespace smg
