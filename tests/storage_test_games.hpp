#pragma once
// Small random storage games for the G1 tests, and an independent brute-force evaluator
// that enumerates every joint outcome (renewable path × every user's action at every stage).

#include <cmath>
#include <functional>
#include <vector>

#include "smg/leader/leader_payoff.hpp"
#include "smg/model/scenario.hpp"
#include "smg/storage_game/storage_game.hpp"
#include "smg/util/random.hpp"

namespace smg::testing {

struct TinyGameSpec {
  std::size_t users = 2;
  int stages = 2, levels = 2;
  std::int32_t dmin = 0, dmax = 2, bmax = 1, cmax = 3;
  bool nonlinear = true;      ///< random utility tables instead of θ
  bool sparse_chain = false;  ///< some zero transition probabilities
};

inline Scenario tiny_scenario(std::uint64_t seed, const TinyGameSpec& spec) {
  Rng rng(seed);
  std::vector<double> forecast, levels;
  for (int t = 0; t < spec.stages; ++t) forecast.push_back(3 + 6 * rng.uniform01());
  for (int l = 0; l < spec.levels; ++l) levels.push_back(l - 0.5 * (spec.levels - 1));
  auto distribution = [&](bool sparse) {
    std::vector<double> row(static_cast<std::size_t>(spec.levels));
    double sum = 0;
    for (double& x : row) sum += (x = (sparse && rng.uniform01() < 0.4) ? 0.0 : 0.1 + rng.uniform01());
    if (sum == 0) row[0] = sum = 1;
    for (double& x : row) x /= sum;
    return row;
  };
  Matrix q;
  for (int l = 0; l < spec.levels; ++l) q.push_back(distribution(spec.sparse_chain));
  Scenario s;
  s.name = "tiny";
  s.chain = RenewableChain(forecast, levels, {q}, distribution(spec.sparse_chain));
  s.pricing = {0.5 + rng.uniform01(), 0.5 + rng.uniform01(), 1, 1};
  s.leader = LeaderCosts{1, 0.1, 1};
  std::vector<UserGroup> groups;
  for (std::size_t i = 0; i < spec.users; ++i) {
    UserGroup g;
    g.key = "users[" + std::to_string(i) + "]";
    g.dmin = spec.dmin, g.dmax = spec.dmax, g.bmax = spec.bmax, g.cmax = spec.cmax;
    g.initial_storage = static_cast<std::int32_t>(rng.uniform_int(0, spec.bmax));
    if (spec.nonlinear) {
      double h = 0;
      for (int c = 0; c <= spec.cmax; ++c) g.utility.push_back(h), h += 1.5 * rng.uniform01();
    } else {
      g.theta = {0.5 + rng.uniform01()};
    }
    groups.push_back(g);
  }
  s.users = Population::from_groups(groups);
  s.validate();
  return s;
}

/// A random mixed policy; `sparsity` is the chance that an action gets probability 0.
inline Policy random_policy(const StorageGame& game, std::uint64_t seed, double sparsity = 0.3) {
  Rng rng(seed);
  Policy p;
  p.probability.assign(game.probabilities(), 0.0);
  for (std::size_t i = 0; i < game.classes(); ++i)
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l)
        for (int b = 0; b < game.storage_levels(i); ++b) {
          double* pi = p.probability.data() + game.probability_index(i, t, l, b);
          const int count = game.action_count(i, b);
          double sum = 0;
          for (int k = 0; k < count; ++k) sum += (pi[k] = rng.uniform01() < sparsity ? 0.0 : rng.uniform01());
          if (sum == 0) pi[rng.uniform_int(0, count - 1)] = sum = 1;
          for (int k = 0; k < count; ++k) pi[k] /= sum;
        }
  return p;
}

struct BruteForceValues {
  std::vector<double> values;
  double leader = 0;
};

/// Enumerates every renewable path and every joint action sequence of every user (each
/// playing its class's strategy independently) with its probability; payoffs straight from
/// docs/model.md 2.3–2.4, per user. Exponential: tiny games only.
inline BruteForceValues brute_force_values(const Scenario& scenario, const StorageGame& game, const Policy& policy) {
  const std::size_t n = game.users();
  const std::vector<std::uint32_t> of = game.user_classes();
  BruteForceValues r;
  r.values.assign(n, 0.0);
  std::vector<int> storage(n);
  for (std::size_t i = 0; i < n; ++i) storage[i] = scenario.users.initial_storage[i];
  std::vector<std::vector<StorageAction>> joints(static_cast<std::size_t>(game.stages()),
                                                 std::vector<StorageAction>(n));
  std::function<void(int, int, double)> stage;
  std::function<void(int, int, double, std::size_t)> choose;
  // choose actions of users i.. at (t, l), then pay and move on
  choose = [&](int t, int l, double p, std::size_t i) {
    if (p == 0) return;
    std::vector<StorageAction>& joint = joints[static_cast<std::size_t>(t)];
    if (i == n) {
      double D = 0;
      for (const StorageAction& a : joint) D += a.demand;
      const double e = scenario.chain.energy(t, l);
      const double price = scenario.pricing.price(D, e, n);
      for (std::size_t j = 0; j < n; ++j)
        r.values[j] += p * (scenario.users.utility(j, joint[j].consumption) - price * joint[j].demand);
      r.leader += p * stage_leader_payoff(*scenario.leader, price, D, e);
      std::vector<int> saved = storage;
      for (std::size_t j = 0; j < n; ++j) storage[j] += joint[j].demand - joint[j].consumption;
      if (t + 1 < game.stages())
        for (int to = 0; to < game.levels(); ++to) stage(t + 1, to, p * scenario.chain.transition(t, l, to));
      storage = saved;
      return;
    }
    const int b = storage[i];
    const std::size_t c = of[i];
    const double* pi = policy.probability.data() + game.probability_index(c, t, l, b);
    for (int k = 0; k < game.action_count(c, b); ++k) {
      joint[i] = game.action(c, b, k);
      choose(t, l, p * pi[k], i + 1);
    }
  };
  stage = [&](int t, int l, double p) { choose(t, l, p, 0); };
  for (int l = 0; l < game.levels(); ++l) stage(0, l, scenario.chain.initial()[l]);
  return r;
}

}  // namespace smg::testing
