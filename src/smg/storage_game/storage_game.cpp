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
  kind_.resize(n_);
  for (auto* base : {&state_base_, &probability_base_, &level_base_}) {
    base->reserve(n_ + 1);
    base->push_back(0);
  }
  for (std::size_t i = 0; i < n_; ++i) {
    // Consecutive users usually share bounds (groups): look at the last kind first.
    auto same = [&](const Kind& k) {
      return k.dmin == u.dmin[i] && k.dmax == u.dmax[i] && k.bmax == u.bmax[i] && k.cmax == u.cmax[i];
    };
    std::size_t k = kinds_.size();
    if (!kinds_.empty() && same(kinds_.back()))
      k = kinds_.size() - 1;
    else
      for (std::size_t j = 0; j < kinds_.size(); ++j)
        if (same(kinds_[j])) k = j;
    if (k == kinds_.size()) {
      Kind kind{u.dmin[i], u.dmax[i], u.bmax[i], u.cmax[i], {}, {}, {}};
      for (int b = 0; b <= kind.bmax; ++b) {
        kind.offset.push_back(static_cast<int>(kind.demand.size()));
        for (std::int32_t d = kind.dmin; d <= kind.dmax; ++d)
          for (std::int32_t c = std::max(0, b + d - kind.bmax); c <= std::min(kind.cmax, b + d); ++c) {
            kind.demand.push_back(d);
            kind.consumption.push_back(c);
          }
        if (static_cast<int>(kind.demand.size()) == kind.offset.back())
          throw Error(
              fmt::format("users: user {} has no feasible action at storage level b = {} (needs some d in {}..{} and "
                          "c in 0..{} with b + d − bmax ≤ c ≤ b + d, bmax = {})",
                          i + 1, b, kind.dmin, kind.dmax, kind.cmax, kind.bmax));
      }
      kind.offset.push_back(static_cast<int>(kind.demand.size()));
      kinds_.push_back(std::move(kind));
    }
    kind_[i] = static_cast<std::int32_t>(k);
    const int levels = kinds_[k].bmax + 1;
    level_base_.push_back(level_base_.back() + static_cast<std::size_t>(levels));
    state_base_.push_back(state_base_.back() + static_cast<std::size_t>(T_ * L_ * levels));
    probability_base_.push_back(probability_base_.back() +
                                static_cast<std::size_t>(T_ * L_) * static_cast<std::size_t>(kinds_[k].offset.back()));
  }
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
    for (int s = 0; s < game.stages() * game.levels(); ++s)
      for (int b = 0; b < game.storage_levels(i); ++b) {
        const int count = game.action_count(i, b);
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

int find_action(const StorageGame& game, std::size_t i, int b, std::int32_t d, std::int32_t c) {
  for (int k = 0; k < game.action_count(i, b); ++k) {
    const StorageAction a = game.action(i, b, k);
    if (a.demand == d && a.consumption == c) return k;
  }
  return -1;
}

PurePolicy lifted_policy(const StorageGame& game, const Population& users, const DemandProfile& demands) {
  require_liftable(users);
  const std::size_t n = game.users();
  SMG_CHECK(demands.users() == n && demands.stage_games() == static_cast<std::size_t>(game.stages() * game.levels()),
            "{} × {} demands for {} users", demands.stage_games(), demands.users(), n);
  PurePolicy pure;
  pure.action.resize(game.states());
  for (std::size_t i = 0; i < n; ++i)
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l)
        for (int b = 0; b < game.storage_levels(i); ++b) {
          const StorageAction a = lifted_action(demands(static_cast<std::size_t>(t * game.levels() + l), i), b);
          const int k = find_action(game, i, b, a.demand, a.consumption);
          SMG_CHECK(k >= 0, "lifted action ({}, {}) infeasible for user {} at b = {}", a.demand, a.consumption, i, b);
          pure.action[game.state_index(i, t, l, b)] = k;
        }
  return pure;
}

}  // namespace smg
