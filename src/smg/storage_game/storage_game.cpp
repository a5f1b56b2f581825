#include "smg/storage_game/storage_game.hpp"

#include <algorithm>

#include "smg/model/error.hpp"

namespace smg {

StorageGame::StorageGame(const Scenario& scenario)
    : n_(scenario.users.size()),
      T_(scenario.chain.stages()),
      L_(scenario.chain.levels()),
      chain_(scenario.chain),
      leader_(scenario.leader) {
  const Population& u = scenario.users;
  SMG_CHECK(n_ > 0, "a storage game needs users");
  for (int t = 0; t < T_; ++t)
    for (int l = 0; l < L_; ++l) {
      const StageCoefficients c = scenario.pricing.coefficients(chain_.energy(t, l), n_);
      a_.push_back(c.a);
      b_.push_back(c.b);
    }
  initial_ = u.initial_storage;
  theta_ = u.theta;
  tables_ = u.utility_tables;
  table_ = u.utility_index.empty() ? std::vector<std::int32_t>(n_, -1) : u.utility_index;
  physics_ = u.physics.empty() ? std::vector<StoragePhysics>(1) : u.physics;
  for (const StoragePhysics& p : physics_) p.validate_stages("users", T_);
  kind_.resize(n_);
  for (auto* base : {&state_base_, &probability_base_, &level_base_}) {
    base->reserve(n_ + 1);
    base->push_back(0);
  }
  const std::size_t S = static_cast<std::size_t>(T_ * L_);
  for (std::size_t i = 0; i < n_; ++i) {
    const std::int32_t physics = u.physics_index.empty() ? 0 : u.physics_index[i];
    // Consecutive users usually share bounds (groups): look at the last kind first.
    auto same = [&](const Kind& k) {
      return k.dmin == u.dmin[i] && k.dmax == u.dmax[i] && k.bmax == u.bmax[i] && k.cmax == u.cmax[i] &&
             k.physics == physics;
    };
    std::size_t k = kinds_.size();
    if (!kinds_.empty() && same(kinds_.back()))
      k = kinds_.size() - 1;
    else
      for (std::size_t j = 0; j < kinds_.size(); ++j)
        if (same(kinds_[j])) k = j;
    if (k == kinds_.size()) {
      Kind kind{u.dmin[i], u.dmax[i], u.bmax[i], u.cmax[i], physics, true, {}, {0}};
      const StoragePhysics& p = physics_[static_cast<std::size_t>(physics)];
      kind.ideal = p.is_default();
      // One table per distinct own generation value (one for all stage games without it).
      std::vector<std::pair<double, std::int32_t>> built;  // (g, its table)
      for (std::size_t s = 0; s < (p.has_generation() ? S : 1); ++s) {
        const int t = static_cast<int>(s) / L_, l = static_cast<int>(s) % L_;
        const double g = p.own_generation(t, chain_.energy(t, l));
        const auto found = std::find_if(built.begin(), built.end(), [g](const auto& e) { return e.first == g; });
        if (found != built.end()) {
          kind.table.push_back(found->second);
          continue;
        }
        built.emplace_back(g, static_cast<std::int32_t>(action_tables_.size()));
        kind.table.push_back(built.back().second);
        action_tables_.push_back(build_table(kind, g, i, t, l));
      }
      for (std::size_t s = 0; s < S; ++s)
        kind.stage_offset.push_back(
            kind.stage_offset.back() +
            static_cast<std::size_t>(
                action_tables_[static_cast<std::size_t>(kind.table[kind.table.size() == 1 ? 0 : s])].offset.back()));
      kinds_.push_back(std::move(kind));
    }
    kind_[i] = static_cast<std::int32_t>(k);
    const int levels = kinds_[k].bmax + 1;
    level_base_.push_back(level_base_.back() + static_cast<std::size_t>(levels));
    state_base_.push_back(state_base_.back() + static_cast<std::size_t>(T_ * L_ * levels));
    probability_base_.push_back(probability_base_.back() + kinds_[k].stage_offset.back());
  }
}

StorageGame::ActionTable StorageGame::build_table(const Kind& u, double g, std::size_t user, int t, int l) const {
  const StoragePhysics& p = physics_[static_cast<std::size_t>(u.physics)];
  ActionTable a;
  for (int b = 0; b <= u.bmax; ++b) {
    a.offset.push_back(static_cast<int>(a.demand.size()));
    for (std::int32_t d = u.dmin; d <= u.dmax; ++d)
      for (std::int32_t c = 0; c <= u.cmax; ++c) {
        const std::optional<StorageStep> step = p.step(b, u.bmax, d, c, g);
        if (!step) continue;
        a.demand.push_back(d);
        a.consumption.push_back(c);
        a.next.push_back(StoragePhysics::round(step->next, u.bmax));
        a.cost.push_back(step->cost);
        a.step.push_back(*step);
      }
    if (static_cast<int>(a.demand.size()) == a.offset.back()) {
      if (p.is_default())
        throw Error(
            fmt::format("users: user {} has no feasible action at storage level b = {} (needs some d in {}..{} and "
                        "c in 0..{} with b + d − bmax ≤ c ≤ b + d, bmax = {})",
                        user + 1, b, u.dmin, u.dmax, u.cmax, u.bmax));
      throw Error(
          fmt::format("users: user {} has no feasible action at storage level b = {} of stage {}, level {} "
                      "(own generation {}; needs some d in {}..{} and c in 0..{} within the battery's limits)",
                      user + 1, b, t + 1, chain_.level(l), g, u.dmin, u.dmax, u.cmax));
    }
  }
  a.offset.push_back(static_cast<int>(a.demand.size()));
  return a;
}

std::uint64_t StorageGame::tree_nodes(std::uint64_t cap) const {
  // Reachable paths of each length: count paths through positive-probability transitions.
  std::vector<long double> paths(static_cast<std::size_t>(L_));
  long double total = 0;
  for (int l = 0; l < L_; ++l) paths[l] = chain_.initial()[l] > 0 ? 1 : 0;
  for (int t = 0; t < T_; ++t) {
    for (long double p : paths) total += p;
    if (total >= static_cast<long double>(cap)) return cap;
    if (t + 1 == T_) break;
    std::vector<long double> next(static_cast<std::size_t>(L_), 0);
    for (int from = 0; from < L_; ++from)
      for (int to = 0; to < L_; ++to)
        if (chain_.transition(t, from, to) > 0) next[to] += paths[from];
    paths = next;
  }
  return static_cast<std::uint64_t>(total);
}

Policy Policy::uniform(const StorageGame& game) {
  Policy p;
  p.probability.resize(game.probabilities());
  // Layout: per user, per (t, l), the actions of b = 0, 1, …, bmax back to back.
  double* out = p.probability.data();
  for (std::size_t i = 0; i < game.users(); ++i)
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l)
        for (int b = 0; b < game.storage_levels(i); ++b) {
          const int count = game.action_count(i, t, l, b);
          out = std::fill_n(out, count, 1.0 / count);
        }
  SMG_CHECK(out == p.probability.data() + p.probability.size(), "uniform policy layout");
  return p;
}

Policy Policy::from_pure(const StorageGame& game, const PurePolicy& pure) {
  SMG_CHECK(pure.action.size() == game.states(), "pure policy has {} states, game {}", pure.action.size(),
            game.states());
  Policy p;
  p.probability.assign(game.probabilities(), 0.0);
  for (std::size_t i = 0; i < game.users(); ++i)
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l)
        for (int b = 0; b < game.storage_levels(i); ++b)
          p.probability[game.probability_index(i, t, l, b) +
                        static_cast<std::size_t>(pure.action[game.state_index(i, t, l, b)])] = 1;
  return p;
}

int find_action(const StorageGame& game, std::size_t i, int t, int l, int b, std::int32_t d, std::int32_t c) {
  for (int k = 0; k < game.action_count(i, t, l, b); ++k) {
    const StorageAction a = game.action(i, t, l, b, k);
    if (a.demand == d && a.consumption == c) return k;
  }
  return -1;
}

PurePolicy lifted_policy(const StorageGame& game, const Population& users, const std::vector<std::int32_t>& demands) {
  require_liftable(users, game.chain());
  const std::size_t n = game.users();
  SMG_CHECK(demands.size() == n * static_cast<std::size_t>(game.stages() * game.levels()), "{} demands for {} users",
            demands.size(), n);
  PurePolicy pure;
  pure.action.resize(game.states());
  for (std::size_t i = 0; i < n; ++i)
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l)
        for (int b = 0; b < game.storage_levels(i); ++b) {
          const StorageAction a =
              lifted_action(demands[static_cast<std::size_t>(t * game.levels() + l) * n + i],
                            deliverable_units(game.physics(i), b), whole_units(game.own_generation(i, t, l)));
          const int k = find_action(game, i, t, l, b, a.demand, a.consumption);
          SMG_CHECK(k >= 0, "lifted action ({}, {}) infeasible for user {} at b = {}", a.demand, a.consumption, i, b);
          pure.action[game.state_index(i, t, l, b)] = k;
        }
  return pure;
}

}  // namespace smg
