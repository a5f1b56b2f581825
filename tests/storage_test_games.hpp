#pragma once
// Small random storage games for the G1 tests, and an independent brute-force evaluator
// that enumerates every joint outcome (renewable path × every user's action at every stage).

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <optional>
#include <stdexcept>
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
  /// Battery physics and own generation of every user (default: ideal storage).
  StoragePhysics physics = {};
  /// If set, user i gets physics with random efficiencies, losses, limits, costs and (every
  /// other user) own generation, drawn from the seed: the random-transition tests.
  bool random_battery = false;
};

/// Random battery physics for the tests: lossy, rate-limited, costly, some own generation.
inline StoragePhysics random_physics(Rng& rng, std::size_t user) {
  StoragePhysics p;
  p.charge_efficiency = 0.6 + 0.4 * rng.uniform01();
  p.discharge_efficiency = 0.6 + 0.4 * rng.uniform01();
  p.standing_loss = 0.2 * rng.uniform01();
  p.charge_limit = rng.uniform01() < 0.5 ? StoragePhysics::kNoLimit : 0.5 + 1.5 * rng.uniform01();
  p.discharge_limit = rng.uniform01() < 0.5 ? StoragePhysics::kNoLimit : 0.5 + 1.5 * rng.uniform01();
  p.throughput_cost = 0.1 * rng.uniform01();
  p.holding_cost = 0.05 * rng.uniform01();
  if (user % 2 == 1) p.generation_share = 0.2 * rng.uniform01();
  return p;
}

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
    g.physics = spec.random_battery ? random_physics(rng, i) : spec.physics;
    if (spec.bmax == 0) {  // the battery keys need a battery; own generation does not
      const auto share = g.physics.generation_share;
      const auto list = g.physics.generation;
      g.physics = {};
      g.physics.generation_share = share;
      g.physics.generation = list;
    }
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

/// A group of `count` users with D = {0..dmax}, B = {0..bmax}, C = {0..cmax}, starting at `initial`.
inline UserGroup group(std::int64_t count, std::int32_t dmax, std::int32_t bmax, std::int32_t cmax, std::int32_t initial) {
  UserGroup g;
  g.count = count;
  g.dmin = 0, g.dmax = dmax, g.bmax = bmax, g.cmax = cmax, g.initial_storage = initial;
  return g;
}

// Seeded random populations: groups drawn from a small pool of user types (so that types
// repeat across groups), counts 1..4, θ or utility tables, storage or none; with `batteries`
// each type also gets random battery physics and (every other type) own generation.
inline Scenario random_population(std::uint64_t seed, bool batteries = false) {
  Rng rng(seed);
  const int stages = static_cast<int>(rng.uniform_int(2, 3)), levels = static_cast<int>(rng.uniform_int(2, 3));
  Scenario s = testing::tiny_scenario(seed, {1, stages, levels, 0, 2, 1, 3, false, seed % 2 == 0});
  std::vector<UserGroup> pool;
  for (int k = 0; k < 3; ++k) {
    const auto dmin = static_cast<std::int32_t>(rng.uniform_int(0, 1));
    const auto dmax = dmin + static_cast<std::int32_t>(rng.uniform_int(0, 2));
    const auto bmax = static_cast<std::int32_t>(rng.uniform_int(0, 2));
    const auto cmax = std::max(dmin, dmax + bmax - static_cast<std::int32_t>(rng.uniform_int(0, 1)));
    UserGroup g = group(1, dmax, bmax, cmax, static_cast<std::int32_t>(rng.uniform_int(0, bmax)));
    g.dmin = dmin;
    if (rng.uniform01() < 0.5) {
      g.theta = {0.5 + rng.uniform01()};
    } else {
      double h = 0;
      for (int c = 0; c <= cmax; ++c) g.utility.push_back(h), h += 1.5 * rng.uniform01();
    }
    if (batteries) {
      g.physics = testing::random_physics(rng, static_cast<std::size_t>(k));
      if (g.bmax == 0) {
        const std::optional<double> share = g.physics.generation_share;
        g.physics = {};
        g.physics.generation_share = share;
      }
    }
    pool.push_back(g);
  }
  std::vector<UserGroup> groups;
  const auto n_groups = rng.uniform_int(2, 5);
  for (std::int64_t k = 0; k < n_groups; ++k) {
    UserGroup g = pool[static_cast<std::size_t>(rng.uniform_int(0, 2))];
    g.count = rng.uniform_int(1, 4);
    g.key = "users[" + std::to_string(k) + "]";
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
          const int count = game.action_count(i, t, l, b);
          double sum = 0;
          for (int k = 0; k < count; ++k) sum += (pi[k] = rng.uniform01() < sparsity ? 0.0 : rng.uniform01());
          if (sum == 0) pi[rng.uniform_int(0, count - 1)] = sum = 1;
          for (int k = 0; k < count; ++k) pi[k] /= sum;
        }
  return p;
}

/// The class policy `pc` of `classes` given to every member of its class in `users`, the
/// same scenario's game of one class per user (UserClasses::PerUser).
inline Policy per_user_copy(const StorageGame& classes, const StorageGame& users, const Policy& pc) {
  const std::vector<std::uint32_t> of = classes.user_classes();
  Policy pu;
  pu.probability.assign(users.probabilities(), 0.0);
  for (std::size_t u = 0; u < users.users(); ++u)
    std::copy_n(pc.probability.begin() + static_cast<std::ptrdiff_t>(classes.probability_index(of[u], 0, 0, 0)),
                users.class_probabilities(u),
                pu.probability.begin() + static_cast<std::ptrdiff_t>(users.probability_index(u, 0, 0, 0)));
  return pu;
}

struct BruteForceValues {
  std::vector<double> values;
  std::vector<double> bills;  ///< E[Σ_t P_t·d_j^t] per user
  double leader = 0;
  /// E[Σ_t P_t·D_t]; E[Σ_t max(0, e_t − D_t)] and E[Σ_t max(0, D_t − e_t)] with D_t as drawn.
  double revenue = 0, exact_surplus = 0, exact_controllable = 0;
  /// The same with D_t at its mean given the renewable path e¹..e^t (SalesTotals).
  double surplus = 0, controllable = 0;
};

/// The battery step written out again from docs/storage-game.md (not StoragePhysics::step):
/// the expected next stored energy and the cost of action (d, c) at level b with own
/// generation g, or nothing if the action is infeasible.
struct ReferenceStep {
  double next = 0, cost = 0;
  double charged = 0, delivered = 0, curtailed = 0, lost = 0;
};
inline std::optional<ReferenceStep> reference_step(const StoragePhysics& p, int b, int bmax, int d, int c, double g) {
  const double held = b - p.standing_loss * b;
  double charged = 0, delivered = 0, curtailed = 0;
  if (c <= d + g) {  // surplus: the battery takes what its rate and room allow, generation is curtailed
    const double surplus = d + g - c;
    charged = std::min({surplus, p.charge_limit, (bmax - held) / p.charge_efficiency});
    curtailed = surplus - charged;
    if (curtailed > g + 1e-9) return std::nullopt;
  } else {
    delivered = c - d - g;
    if (delivered > p.discharge_limit + 1e-9 || delivered > p.discharge_efficiency * held + 1e-9) return std::nullopt;
  }
  const double next = held + p.charge_efficiency * charged - delivered / p.discharge_efficiency;
  return ReferenceStep{next,      p.throughput_cost * (charged + delivered) + p.holding_cost * b,
                       charged,   delivered,
                       curtailed, b + charged - delivered - next};
}

/// Own generation at stage t with energy e, from the scenario's keys.
inline double reference_generation(const StoragePhysics& p, int t, double e) {
  if (p.generation_share) return *p.generation_share * (e > 0 ? e : 0);
  return p.generation.empty() ? 0 : p.generation[static_cast<std::size_t>(t)];
}

/// A pure strategy of one user that may use the whole history: the local action index given
/// the renewable path l¹..l^t (path.size() = t + 1) and the user's own storage level.
using HistoryStrategy = std::function<int(const std::vector<int>& path, int b)>;

/// Enumerates every renewable path, every joint action sequence of every user (each playing
/// its class's strategy independently; user `deviator`, if any, plays `deviation` instead) and
/// every outcome of every user's storage lottery (lower or upper neighbour of the expected
/// next energy, keeping its mean), with its probability; payoffs straight from docs/model.md 2.3–2.4
/// and the battery costs, per user. Exponential: tiny games only.
inline BruteForceValues brute_force_values(const Scenario& scenario, const StorageGame& game, const Policy& policy,
                                           std::size_t deviator = static_cast<std::size_t>(-1),
                                           const HistoryStrategy& deviation = {}) {
  const std::size_t n = game.users();
  const std::vector<std::uint32_t> of = game.user_classes();
  const Population& users = scenario.users;
  BruteForceValues r;
  r.values.assign(n, 0.0);
  r.bills.assign(n, 0.0);
  std::vector<int> storage(n), path;
  for (std::size_t i = 0; i < n; ++i) storage[i] = users.initial_storage[i];
  std::vector<std::vector<StorageAction>> joints(static_cast<std::size_t>(game.stages()),
                                                 std::vector<StorageAction>(n));
  std::vector<std::vector<double>> nexts(static_cast<std::size_t>(game.stages()), std::vector<double>(n));
  std::map<std::vector<int>, std::array<double, 3>> prefixes;  // path e¹..e^t → (Pr, Σ Pr·D_t, e_t)
  std::function<void(int, int, double)> stage;
  std::function<void(int, int, double, std::size_t)> choose;
  std::function<void(int, int, double, std::size_t, std::vector<int>&)> move;
  // users j.. draw their next level (lower or upper neighbour), then the chain moves on
  move = [&](int t, int l, double p, std::size_t j, std::vector<int>& next) {
    if (p == 0) return;
    if (j == n) {
      const std::vector<int> saved = storage;
      storage = next;
      for (int to = 0; to < game.levels(); ++to) {
        path.push_back(to);
        stage(t + 1, to, p * scenario.chain.transition(t, l, to));
        path.pop_back();
      }
      storage = saved;
      return;
    }
    const double beta = nexts[static_cast<std::size_t>(t)][j];
    const double low = std::floor(beta + 1e-9), high = beta - low > 1e-9 ? beta - low : 0.0;
    next[j] = static_cast<int>(low);
    move(t, l, p * (1 - high), j + 1, next);
    if (high > 0) {
      next[j] = static_cast<int>(low) + 1;
      move(t, l, p * high, j + 1, next);
    }
  };
  // choose actions of users i.. at (t, l), then pay and move on
  choose = [&](int t, int l, double p, std::size_t i) {
    if (p == 0) return;
    std::vector<StorageAction>& joint = joints[static_cast<std::size_t>(t)];
    if (i == n) {
      double D = 0;
      for (const StorageAction& a : joint) D += a.demand;
      const double e = scenario.chain.energy(t, l);
      const double price = scenario.pricing.price(D, t, l, e, n);
      for (std::size_t j = 0; j < n; ++j) {
        const StoragePhysics& physics = users.storage_physics(j);
        const std::optional<ReferenceStep> step =
            reference_step(physics, storage[j], users.bmax[j], joint[j].demand, joint[j].consumption,
                           reference_generation(physics, t, e));
        if (!step) throw std::logic_error("the game offers an action the reference dynamics forbid");
        r.values[j] += p * (users.utility(j, joint[j].consumption) - price * joint[j].demand - step->cost);
        r.bills[j] += p * price * joint[j].demand;
        nexts[static_cast<std::size_t>(t)][j] = step->next;
      }
      r.leader += p * stage_leader_payoff(*scenario.leader, price, D, e);
      r.revenue += p * price * D;
      r.exact_surplus += p * std::max(0.0, e - D);
      r.exact_controllable += p * std::max(0.0, D - e);
      std::array<double, 3>& prefix = prefixes[path];
      prefix[0] += p, prefix[1] += p * D, prefix[2] = e;
      if (t + 1 < game.stages()) {
        std::vector<int> next(n);
        move(t, l, p, 0, next);
      }
      return;
    }
    const int b = storage[i];
    const std::size_t c = of[i];
    if (i == deviator) {
      const int k = deviation(path, b);
      joint[i] = game.action(c, t, l, b, k);
      choose(t, l, p, i + 1);
      return;
    }
    const double* pi = policy.probability.data() + game.probability_index(c, t, l, b);
    for (int k = 0; k < game.action_count(c, t, l, b); ++k) {
      joint[i] = game.action(c, t, l, b, k);
      choose(t, l, p * pi[k], i + 1);
    }
  };
  stage = [&](int t, int l, double p) { choose(t, l, p, 0); };
  for (int l = 0; l < game.levels(); ++l) {
    path = {l};
    stage(0, l, scenario.chain.initial()[l]);
  }
  for (const auto& [prefix, sums] : prefixes) {
    const double mean = sums[1] / sums[0];
    r.surplus += sums[0] * std::max(0.0, sums[2] - mean);
    r.controllable += sums[0] * std::max(0.0, mean - sums[2]);
  }
  return r;
}

}  // namespace smg::testing
