#include "smg/storage_game/storage_game.hpp"

#include <algorithm>
#include <limits>
#include <optional>
#include <tuple>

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

/// What makes users identical (UserClasses::Identical): θ (or the canonical utility table),
/// D, B, C and the initial storage.
struct UserKey {
  std::int32_t table = -1;  // canonical table, −1 for linear θ·c
  double theta = 0;
  std::int32_t dmin = 0, dmax = 0, bmax = 0, cmax = 0, initial = 0;
  auto tie() const { return std::tie(table, theta, dmin, dmax, bmax, cmax, initial); }
  bool operator==(const UserKey& o) const { return tie() == o.tie(); }
  bool operator<(const UserKey& o) const { return tie() < o.tie(); }
};

std::size_t checked_product(std::size_t a, std::size_t b) {
  if (b != 0 && a > std::numeric_limits<std::size_t>::max() / b)
    throw Error("users", fmt::format("the storage game's layout overflows ({} × {})", a, b));
  return a * b;
}

std::size_t checked_sum(std::size_t a, std::size_t b) {
  if (a > std::numeric_limits<std::size_t>::max() - b)
    throw Error("users", fmt::format("the storage game's layout overflows ({} + {})", a, b));
  return a + b;
}

}  // namespace

StorageGame::StorageGame(const Scenario& scenario, UserClasses grouping)
    : users_(scenario.users.size()),
      T_(scenario.chain.stages()),
      L_(scenario.chain.levels()),
      chain_(scenario.chain),
      leader_(scenario.leader) {
  const Population& u = scenario.users;
  const std::size_t n = users_;
  SMG_CHECK(n > 0, "a storage game needs users");
  for (int t = 0; t < T_; ++t)
    for (int l = 0; l < L_; ++l) {
      const StageCoefficients c = scenario.pricing.coefficients(chain_.energy(t, l), n);
      a_.push_back(c.a);
      b_.push_back(c.b);
    }
  // Utility tables with the same values are one table.
  std::vector<std::int32_t> canonical(u.utility_tables.size());
  for (std::size_t k = 0; k < u.utility_tables.size(); ++k) {
    std::size_t j = 0;
    while (j < tables_.size() && tables_[j] != u.utility_tables[k]) ++j;
    if (j == tables_.size()) tables_.push_back(u.utility_tables[k]);
    canonical[k] = static_cast<std::int32_t>(j);
  }
  auto key = [&](std::size_t i) {
    const std::int32_t table = u.linear_utility(i) ? -1 : canonical[static_cast<std::size_t>(u.utility_index[i])];
    return UserKey{table,     table < 0 ? u.theta[i] : 0.0, u.dmin[i], u.dmax[i], u.bmax[i],
                   u.cmax[i], u.initial_storage[i]};
  };
  // Runs of consecutive identical users (a group is usually one run); with PerUser every
  // user is a run and a class.
  std::vector<UserKey> run_key;
  for (std::size_t i = 0; i < n; ++i) {
    UserKey k = key(i);
    if (grouping == UserClasses::Identical && !run_key.empty() && run_key.back() == k) continue;
    run_begin_.push_back(i);
    run_key.push_back(k);
  }
  const std::size_t runs = run_begin_.size();
  run_class_.assign(runs, 0);
  // Classes of runs with equal keys, numbered by their first run (= first member).
  std::vector<std::size_t> first_run;  // per class
  if (grouping == UserClasses::PerUser) {
    for (std::size_t r = 0; r < runs; ++r) run_class_[r] = static_cast<std::uint32_t>(r), first_run.push_back(r);
  } else {
    std::vector<std::size_t> order(runs);
    for (std::size_t r = 0; r < runs; ++r) order[r] = r;
    std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
      return run_key[x] < run_key[y] || (run_key[x] == run_key[y] && x < y);
    });
    std::vector<std::size_t> leader(runs);  // the first run of each run's key
    for (std::size_t j = 0; j < runs; ++j)
      leader[order[j]] = j > 0 && run_key[order[j]] == run_key[order[j - 1]] ? leader[order[j - 1]] : order[j];
    std::vector<std::uint32_t> id(runs, 0);
    for (std::size_t r = 0; r < runs; ++r) {
      if (leader[r] == r) {
        if (first_run.size() >= std::numeric_limits<std::uint32_t>::max())
          throw Error("users", "more than 2^32 − 1 classes of users");
        id[r] = static_cast<std::uint32_t>(first_run.size());
        first_run.push_back(r);
      }
      run_class_[r] = id[leader[r]];
    }
  }
  const std::size_t classes = first_run.size();
  count_.assign(classes, 0);
  for (std::size_t r = 0; r < runs; ++r)
    count_[run_class_[r]] += static_cast<std::int64_t>((r + 1 < runs ? run_begin_[r + 1] : n) - run_begin_[r]);

  // Per class: its first member's parameters and its share of the layout.
  kind_.resize(classes);
  const std::size_t stage_games = static_cast<std::size_t>(T_) * static_cast<std::size_t>(L_);
  for (auto* base : {&state_base_, &probability_base_, &level_base_}) {
    base->reserve(classes + 1);
    base->push_back(0);
  }
  for (std::size_t c = 0; c < classes; ++c) {
    const UserKey& k0 = run_key[first_run[c]];
    const std::size_t i = run_begin_[first_run[c]];
    first_user_.push_back(i);
    initial_.push_back(k0.initial);
    theta_.push_back(k0.theta);
    table_.push_back(k0.table);
    // Consecutive classes usually share bounds: look at the last kind first.
    auto same = [&](const Kind& k) {
      return k.dmin == k0.dmin && k.dmax == k0.dmax && k.bmax == k0.bmax && k.cmax == k0.cmax;
    };
    std::size_t kk = kinds_.size();
    if (!kinds_.empty() && same(kinds_.back()))
      kk = kinds_.size() - 1;
    else
      for (std::size_t j = 0; j < kinds_.size(); ++j)
        if (same(kinds_[j])) kk = j;
    if (kk == kinds_.size()) {
      Kind kind{k0.dmin, k0.dmax, k0.bmax, k0.cmax, {}, {}, {}};
      // Sizes first, overflow-safe, before anything is allocated: the solvers index a class's
      // T·L·(bmax + 1) states and T·L·A action probabilities (A: actions summed over b) in int.
      constexpr std::int64_t kIndexLimit = std::numeric_limits<int>::max();
      const std::optional<std::int64_t> stage_count = product(T_, L_);
      const std::optional<std::int64_t> states =
          stage_count ? product(*stage_count, std::int64_t{kind.bmax} + 1) : std::nullopt;
      if (!states || *states > kIndexLimit)
        throw Error("users",
                    fmt::format("user {} has {} stages × {} renewable levels × {} storage levels = {} states, "
                                "more than the limit of {} states per user; reduce bmax or the horizon",
                                i + 1, T_, L_, std::int64_t{kind.bmax} + 1,
                                states ? fmt::format("{}", *states) : std::string("more than 2^63"), kIndexLimit));
      const std::int64_t action_limit = kIndexLimit / *stage_count;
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
                        i + 1, kind.dmin, kind.dmax, kind.bmax, kind.cmax, action_limit, kIndexLimit, *stage_count));
      require_memory(static_cast<long double>(actions) * 2 * sizeof(std::int32_t),
                     fmt::format("the action table of user {} ({} actions (d, c) over {} storage levels)", i + 1,
                                 actions, std::int64_t{kind.bmax} + 1),
                     "users", "reduce the demand range, bmax or cmax");
      kind.offset.reserve(static_cast<std::size_t>(kind.bmax) + 2);
      kind.demand.reserve(static_cast<std::size_t>(actions));
      kind.consumption.reserve(static_cast<std::size_t>(actions));
      for (int b = 0; b <= kind.bmax; ++b) {
        kind.offset.push_back(kind.demand.size());
        for (std::int32_t d = kind.dmin; d <= kind.dmax; ++d)
          for (std::int32_t cc = std::max(0, b + d - kind.bmax); cc <= std::min(kind.cmax, b + d); ++cc) {
            kind.demand.push_back(d);
            kind.consumption.push_back(cc);
          }
      }
      SMG_CHECK(static_cast<std::int64_t>(kind.demand.size()) == actions, "{} actions counted, {} built", actions,
                kind.demand.size());
      kind.offset.push_back(kind.demand.size());
      kinds_.push_back(std::move(kind));
    }
    kind_[c] = static_cast<std::int32_t>(kk);
    const std::size_t levels = static_cast<std::size_t>(kinds_[kk].bmax) + 1;
    level_base_.push_back(checked_sum(level_base_.back(), levels));
    state_base_.push_back(checked_sum(state_base_.back(), checked_product(stage_games, levels)));
    probability_base_.push_back(
        checked_sum(probability_base_.back(), checked_product(stage_games, kinds_[kk].offset.back())));
  }
}

std::vector<std::uint32_t> StorageGame::user_classes() const {
  std::vector<std::uint32_t> out(users_);
  for (std::size_t r = 0; r < run_begin_.size(); ++r)
    std::fill(out.begin() + static_cast<std::ptrdiff_t>(run_begin_[r]),
              out.begin() + static_cast<std::ptrdiff_t>(r + 1 < run_begin_.size() ? run_begin_[r + 1] : users_),
              run_class_[r]);
  return out;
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

void require_policy_memory(const StorageGame& game) {
  require_memory(static_cast<long double>(game.probabilities()) * sizeof(double),
                 fmt::format("a mixed policy of the storage game ({} classes of identical users, {} (state, action) "
                             "pairs)",
                             game.classes(), game.probabilities()),
                 "users", "fewer distinct users (classes) or smaller D, B, C would fit");
}

Policy Policy::uniform(const StorageGame& game) {
  require_policy_memory(game);
  Policy p;
  p.probability.resize(game.probabilities());
  // Layout: per class, per (t, l), the actions of b = 0, 1, …, bmax back to back.
  double* out = p.probability.data();
  for (std::size_t i = 0; i < game.classes(); ++i)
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
  require_policy_memory(game);
  Policy p;
  p.probability.assign(game.probabilities(), 0.0);
  for (std::size_t i = 0; i < game.classes(); ++i)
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
  const std::size_t S = static_cast<std::size_t>(game.stages()) * static_cast<std::size_t>(game.levels());
  SMG_CHECK(users.size() == n && demands.users() == n && demands.stage_games() == S, "{} × {} demands for {} users",
            demands.stage_games(), demands.users(), n);
  const std::vector<std::uint32_t> of = game.user_classes();
  for (std::size_t u = 0; u < n; ++u) {
    const std::size_t first = game.first_user(of[u]);
    for (std::size_t s = 0; s < S; ++s)
      if (demands(s, u) != demands(s, first))
        throw Error(
            fmt::format("users {} and {} of one class have different demands ({} and {}) at stage game {}; a "
                        "policy per class cannot hold them (build the game per user)",
                        first + 1, u + 1, demands(s, first), demands(s, u), s + 1));
  }
  PurePolicy pure;
  pure.action.resize(game.states());
  for (std::size_t i = 0; i < game.classes(); ++i)
    for (int t = 0; t < game.stages(); ++t)
      for (int l = 0; l < game.levels(); ++l)
        for (int b = 0; b < game.storage_levels(i); ++b) {
          const std::size_t s = static_cast<std::size_t>(t * game.levels() + l);
          const StorageAction a = lifted_action(demands(s, game.first_user(i)), b);
          const int k = find_action(game, i, b, a.demand, a.consumption);
          SMG_CHECK(k >= 0, "lifted action ({}, {}) infeasible for class {} at b = {}", a.demand, a.consumption, i, b);
          pure.action[game.state_index(i, t, l, b)] = k;
        }
  return pure;
}

}  // namespace smg
