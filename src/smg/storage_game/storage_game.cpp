#include "smg/storage_game/storage_game.hpp"

#include <algorithm>
#include <limits>

#include "smg/model/error.hpp"

namespace smg {
namespace {

/// Feasible actions (d, c) of one user at storage level b, counted without enumerating
/// them: with s = b + d available, c ranges over [max(0, s − bmax), min(cmax, s)], so
/// f(s) = min(cmax, s) − max(0, s − bmax) + 1 (≥ 1 for s ≤ cmax + bmax, 0 beyond), and the
/// count is Σ_{s = b + dmin}^{b + dmax} f(s) = G(b + dmax) − G(b + dmin − 1), G the prefix
/// sum of f in closed form. Every term stays below 2^62 for levels ≤ 2^30.
std::int64_t actions_at_level(std::int64_t dmin, std::int64_t dmax, std::int64_t bmax, std::int64_t cmax,
                              std::int64_t b) {
  auto sum_min = [](std::int64_t c, std::int64_t x) {  // Σ_{s=0}^{x} min(c, s)
    return x <= c ? x * (x + 1) / 2 : c * (c + 1) / 2 + c * (x - c);
  };
  auto sum_excess = [](std::int64_t m, std::int64_t x) {  // Σ_{s=0}^{x} max(0, s − m)
    return x <= m ? 0 : (x - m) * (x - m + 1) / 2;
  };
  auto G = [&](std::int64_t x) -> std::int64_t {
    x = std::min(x, cmax + bmax);
    return x < 0 ? 0 : sum_min(cmax, x) - sum_excess(bmax, x) + x + 1;
  };
  return G(b + dmax) - G(b + dmin - 1);
}

/// a·b, or nullopt if it overflows std::int64_t.
std::optional<std::int64_t> product(std::int64_t a, std::int64_t b) {
  std::int64_t r = 0;
  if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
  return r;
}

}  // namespace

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
      // Sizes first, overflow-safe, before anything is allocated: the solvers index a user's
      // T·L·(bmax + 1) states and T·L·A action probabilities (A: actions summed over b) in int.
      constexpr std::int64_t kIndexLimit = std::numeric_limits<int>::max();
      const std::optional<std::int64_t> stage_games = product(T_, L_);
      const std::optional<std::int64_t> states =
          stage_games ? product(*stage_games, std::int64_t{kind.bmax} + 1) : std::nullopt;
      if (!states || *states > kIndexLimit)
        throw Error("users",
                    fmt::format("user {} has {} stages × {} renewable levels × {} storage levels = {} states, "
                                "more than the limit of {} states per user; reduce bmax or the horizon",
                                i + 1, T_, L_, std::int64_t{kind.bmax} + 1,
                                states ? fmt::format("{}", *states) : std::string("more than 2^63"), kIndexLimit));
      const std::int64_t action_limit = kIndexLimit / *stage_games;
      std::int64_t actions = 0;
      for (std::int64_t b = 0; b <= kind.bmax && actions <= action_limit; ++b) {
        const std::int64_t here = actions_at_level(kind.dmin, kind.dmax, kind.bmax, kind.cmax, b);
        if (here == 0)
          throw Error(
              fmt::format("users: user {} has no feasible action at storage level b = {} (needs some d in {}..{} and "
                          "c in 0..{} with b + d − bmax ≤ c ≤ b + d, bmax = {})",
                          i + 1, b, kind.dmin, kind.dmax, kind.cmax, kind.bmax));
        actions += here;
      }
      if (actions > action_limit)
        throw Error(
            "users",
            fmt::format("user {} (dmin = {}, dmax = {}, bmax = {}, cmax = {}) has more than {} feasible "
                        "actions (d, c) per stage game, so more than the limit of {} action probabilities "
                        "per user over {} stage games; reduce the demand range, bmax or cmax",
                        i + 1, kind.dmin, kind.dmax, kind.bmax, kind.cmax, action_limit, kIndexLimit, *stage_games));
      require_memory(static_cast<long double>(actions) * 2 * sizeof(std::int32_t),
                     fmt::format("the action table of user {} ({} actions (d, c) over {} storage levels)", i + 1,
                                 actions, std::int64_t{kind.bmax} + 1),
                     "users", "reduce the demand range, bmax or cmax");
      kind.offset.reserve(static_cast<std::size_t>(kind.bmax) + 2);
      kind.demand.reserve(static_cast<std::size_t>(actions));
      kind.consumption.reserve(static_cast<std::size_t>(actions));
      for (int b = 0; b <= kind.bmax; ++b) {
        kind.offset.push_back(static_cast<int>(kind.demand.size()));
        for (std::int32_t d = kind.dmin; d <= kind.dmax; ++d)
          for (std::int32_t c = std::max(0, b + d - kind.bmax); c <= std::min(kind.cmax, b + d); ++c) {
            kind.demand.push_back(d);
            kind.consumption.push_back(c);
          }
      }
      SMG_CHECK(static_cast<std::int64_t>(kind.demand.size()) == actions, "{} actions counted, {} built", actions,
                kind.demand.size());
      kind.offset.push_back(static_cast<int>(kind.demand.size()));
      kinds_.push_back(std::move(kind));
    }
    kind_[i] = static_cast<std::int32_t>(k);
    const int levels = kinds_[k].bmax + 1;
    level_base_.push_back(level_base_.back() + static_cast<std::size_t>(levels));
    state_base_.push_back(state_base_.back() + static_cast<std::size_t>(T_) * static_cast<std::size_t>(L_) *
                                                   static_cast<std::size_t>(levels));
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
