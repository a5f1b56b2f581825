#include "smg/storage_game/storage_game.hpp"

#include <algorithm>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <tuple>
#include <type_traits>

#include "smg/util/error.hpp"
#include "smg/util/memory_budget.hpp"
#include "smg/util/random.hpp"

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
/// D, B, C, the initial storage and the battery physics (with own generation).
struct UserKey {
  std::int32_t table = -1;  // canonical table, −1 for linear θ·c
  double theta = 0;
  std::int32_t dmin = 0, dmax = 0, bmax = 0, cmax = 0, initial = 0, physics = 0;
  auto tie() const { return std::tie(table, theta, dmin, dmax, bmax, cmax, initial, physics); }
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

namespace {

/// Users grouped into classes: runs of consecutive identical users (a group is usually one
/// run; with PerUser every user is a run), and classes of runs with equal keys, numbered by
/// their first run (= first member).
struct Grouping {
  std::vector<UserKey> run_key;
  std::vector<std::size_t> run_begin, first_run;  // per run, per class
  std::vector<std::uint32_t> run_class;           // per run
};

/// StorageGame::stream_key: the parameters' values (a utility table by its values, not its
/// index) and the rank, chained through SplitMix64.
std::uint64_t class_stream_key(const UserKey& k, const std::vector<double>* table, std::uint64_t rank) {
  std::uint64_t h = stream_seed(0x5347'5354'4f52'4147ull, rank);  // "SGSTORAG"
  auto mix = [&h](std::uint64_t v) { h = stream_seed(h, v); };
  auto mix_double = [&mix](double x) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &x, sizeof bits);
    mix(bits);
  };
  if (table) {
    mix(table->size());
    for (double x : *table) mix_double(x);
  } else {
    mix_double(k.theta);
  }
  for (std::int32_t v : {k.dmin, k.dmax, k.bmax, k.cmax, k.initial, k.physics}) mix(static_cast<std::uint32_t>(v));
  return h;
}

Grouping group_users(const Population& u, const std::vector<std::int32_t>& canonical, UserClasses grouping) {
  auto key = [&](std::size_t i) {
    const std::int32_t table = u.linear_utility(i) ? -1 : canonical[static_cast<std::size_t>(u.utility_index[i])];
    return UserKey{table,
                   table < 0 ? u.theta[i] : 0.0,
                   u.dmin[i],
                   u.dmax[i],
                   u.bmax[i],
                   u.cmax[i],
                   u.initial_storage[i],
                   u.physics_index.empty() ? 0 : u.physics_index[i]};
  };
  Grouping g;
  for (std::size_t i = 0; i < u.size(); ++i) {
    UserKey k = key(i);
    if (grouping == UserClasses::Identical && !g.run_key.empty() && g.run_key.back() == k) continue;
    g.run_begin.push_back(i);
    g.run_key.push_back(k);
  }
  const std::size_t runs = g.run_begin.size();
  g.run_class.assign(runs, 0);
  if (grouping == UserClasses::PerUser) {
    for (std::size_t r = 0; r < runs; ++r) g.run_class[r] = static_cast<std::uint32_t>(r), g.first_run.push_back(r);
    return g;
  }
  std::vector<std::size_t> order(runs);
  for (std::size_t r = 0; r < runs; ++r) order[r] = r;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return g.run_key[x] < g.run_key[y] || (g.run_key[x] == g.run_key[y] && x < y);
  });
  std::vector<std::size_t> leader(runs);  // the first run of each run's key
  for (std::size_t j = 0; j < runs; ++j)
    leader[order[j]] = j > 0 && g.run_key[order[j]] == g.run_key[order[j - 1]] ? leader[order[j - 1]] : order[j];
  std::vector<std::uint32_t> id(runs, 0);
  for (std::size_t r = 0; r < runs; ++r) {
    if (leader[r] == r) {
      if (g.first_run.size() >= std::numeric_limits<std::uint32_t>::max())
        throw Error("users", "more than 2^32 − 1 classes of users");
      id[r] = static_cast<std::uint32_t>(g.first_run.size());
      g.first_run.push_back(r);
    }
    g.run_class[r] = id[leader[r]];
  }
  return g;
}

}  // namespace

void StorageGame::require_price_rule(const PricingRule& pricing) {
  pricing.require_affine("the storage game G1 (smg learn, and smg solve or price when storage matters)",
                         "its fictitious-play and MDP beliefs are the others' expected demands, which determine the "
                         "expected price only when P is affine in D");
}

// Every check here (the price rule, the layout, a class's states and actions) names its place
// in the scenario's file, for every caller (smg solve, learn, evaluate, price, report, Python).
StorageGame::StorageGame(const Scenario& scenario, UserClasses grouping) try
    : users_(scenario.users.size()),
      T_(scenario.chain.stages()),
      L_(scenario.chain.levels()),
      chain_(scenario.chain),
      leader_(scenario.leader) {
  require_price_rule(scenario.pricing);
  const Population& u = scenario.users;
  SMG_CHECK(users_ > 0, "a storage game needs users");
  for (int t = 0; t < T_; ++t)
    for (int l = 0; l < L_; ++l) {
      const StageCoefficients c = scenario.pricing.coefficients(t, l, chain_.energy(t, l), users_);
      a_.push_back(c.a);
      b_.push_back(c.b);
    }
  physics_ = u.physics.empty() ? std::vector<StoragePhysics>(1) : u.physics;
  for (const StoragePhysics& p : physics_) p.validate_stages("users", T_);
  // Utility tables with the same values are one table.
  std::vector<std::int32_t> canonical(u.utility_tables.size());
  for (std::size_t k = 0; k < u.utility_tables.size(); ++k) {
    std::size_t j = 0;
    while (j < tables_.size() && tables_[j] != u.utility_tables[k]) ++j;
    if (j == tables_.size()) tables_.push_back(u.utility_tables[k]);
    canonical[k] = static_cast<std::int32_t>(j);
  }
  Grouping g = group_users(u, canonical, grouping);
  run_begin_ = std::move(g.run_begin);
  run_class_ = std::move(g.run_class);
  const std::size_t classes = g.first_run.size(), runs = run_begin_.size();
  count_.assign(classes, 0);
  for (std::size_t r = 0; r < runs; ++r)
    count_[run_class_[r]] += static_cast<std::int64_t>((r + 1 < runs ? run_begin_[r + 1] : users_) - run_begin_[r]);

  // Per class: its first member's parameters and its share of the layout.
  kind_.resize(classes);
  const std::size_t stage_games = static_cast<std::size_t>(T_) * static_cast<std::size_t>(L_);
  for (auto* base : {&state_base_, &probability_base_, &level_base_}) {
    base->reserve(classes + 1);
    base->push_back(0);
  }
  std::map<UserKey, std::uint64_t> rank;  // classes with the same parameters so far
  for (std::size_t c = 0; c < classes; ++c) {
    const UserKey& k0 = g.run_key[g.first_run[c]];
    const std::size_t i = run_begin_[g.first_run[c]];
    first_user_.push_back(i);
    stream_key_.push_back(
        class_stream_key(k0, k0.table < 0 ? nullptr : &tables_[static_cast<std::size_t>(k0.table)], rank[k0]++));
    initial_.push_back(k0.initial);
    theta_.push_back(k0.theta);
    table_.push_back(k0.table);
    std::size_t kk = 0;
    try {  // a limit of the storage game (states, actions per user): the user's [[users]] group
      kk = kind_of({k0.dmin, k0.dmax, k0.bmax, k0.cmax, k0.physics}, i);
    } catch (const Error& e) {
      if (e.key() != "users" || u.group_keys.empty()) throw;
      throw Error(u.group_keys[u.group_of(i)], e.detail());
    }
    kind_[c] = static_cast<std::int32_t>(kk);
    const std::size_t levels = static_cast<std::size_t>(kinds_[kk].bmax) + 1;
    level_base_.push_back(checked_sum(level_base_.back(), levels));
    state_base_.push_back(checked_sum(state_base_.back(), checked_product(stage_games, levels)));
    probability_base_.push_back(checked_sum(probability_base_.back(), kinds_[kk].stage_offset.back()));
  }
} catch (const Error& e) {
  rethrow_at_scenario_place(scenario, e);  // "a.toml:15: users[1]: user 3 has …"
}

std::size_t StorageGame::kind_of(const KindBounds& k0, std::size_t user) {
  // Consecutive classes usually share bounds: look at the last kind first.
  auto same = [&](const Kind& k) {
    return k.dmin == k0.dmin && k.dmax == k0.dmax && k.bmax == k0.bmax && k.cmax == k0.cmax && k.physics == k0.physics;
  };
  if (!kinds_.empty() && same(kinds_.back())) return kinds_.size() - 1;
  for (std::size_t j = 0; j < kinds_.size(); ++j)
    if (same(kinds_[j])) return j;
  const StoragePhysics& p = physics_[static_cast<std::size_t>(k0.physics)];
  Kind kind{k0.dmin, k0.dmax, k0.bmax, k0.cmax, k0.physics, p.is_default(), {}, {0}, 0};
  const std::int64_t actions = count_actions(kind, user);
  add_action_tables(kind, user, actions);
  kinds_.push_back(std::move(kind));
  return kinds_.size() - 1;
}

namespace {
constexpr std::int64_t kIndexLimit = std::numeric_limits<int>::max();
}  // namespace

Error StorageGame::too_many_actions(const Kind& kind, std::size_t user) const {
  const std::int64_t stage_count = std::int64_t{T_} * L_;
  return Error("users", fmt::format("user {} (dmin = {}, dmax = {}, bmax = {}, cmax = {}) has more than {} feasible "
                                    "actions (d, c) per stage game, so more than the limit of {} action probabilities "
                                    "per user over {} stage games; reduce the demand range, bmax or cmax",
                                    user + 1, kind.dmin, kind.dmax, kind.bmax, kind.cmax, kIndexLimit / stage_count,
                                    kIndexLimit, stage_count));
}

std::int64_t StorageGame::count_actions(const Kind& kind, std::size_t user) const {
  // Sizes first, overflow-safe, before anything is allocated: the solvers index a class's
  // T·L·(bmax + 1) states and its action probabilities (Σ over stage games and levels) in int.
  const std::optional<std::int64_t> stage_count = product(T_, L_);
  const std::optional<std::int64_t> states =
      stage_count ? product(*stage_count, std::int64_t{kind.bmax} + 1) : std::nullopt;
  if (!states || *states > kIndexLimit)
    throw Error("users", fmt::format("user {} has {} stages × {} renewable levels × {} storage levels = {} states, "
                                     "more than the limit of {} states per user; reduce bmax or the horizon",
                                     user + 1, T_, L_, std::int64_t{kind.bmax} + 1,
                                     states ? fmt::format("{}", *states) : std::string("more than 2^63"), kIndexLimit));
  const std::int64_t action_limit = kIndexLimit / *stage_count;
  // Ideal storage: the exact count in closed form; with physics an upper bound (every d, c).
  if (!kind.ideal) {
    const long double bound = static_cast<long double>(kind.bmax + 1) *
                              static_cast<long double>(std::int64_t{kind.dmax} - kind.dmin + 1) *
                              static_cast<long double>(std::int64_t{kind.cmax} + 1);
    return bound > static_cast<long double>(kIndexLimit) ? kIndexLimit : static_cast<std::int64_t>(bound);
  }
  std::int64_t actions = 0;
  for (std::int64_t b = 0; b <= kind.bmax && actions <= action_limit; ++b) {
    const std::int64_t here = actions_at_level(kind.dmin, kind.dmax, kind.bmax, kind.cmax, b);
    if (here == 0)
      throw Error(
          fmt::format("users: user {} has no feasible action at storage level b = {} (needs some d in {}..{} "
                      "and c in 0..{} with b + d − bmax ≤ c ≤ b + d, bmax = {})",
                      user + 1, b, kind.dmin, kind.dmax, kind.cmax, kind.bmax));
    actions += here;
  }
  if (actions > action_limit) throw too_many_actions(kind, user);
  return actions;
}

void StorageGame::add_action_tables(Kind& kind, std::size_t user, std::int64_t actions) {
  const StoragePhysics& p = physics_[static_cast<std::size_t>(kind.physics)];
  const std::size_t stage_games = static_cast<std::size_t>(T_) * static_cast<std::size_t>(L_);
  // One table per distinct own generation value (one for all stage games without it).
  const std::size_t tables = p.has_generation() ? stage_games : 1;
  constexpr std::size_t kActionBytes =
      2 * sizeof(std::int32_t) + sizeof(StorageTransition) + sizeof(double) + sizeof(StorageStep);
  require_memory(static_cast<long double>(actions) * static_cast<long double>(tables) * kActionBytes,
                 fmt::format("the action tables of user {} ({} {}actions (d, c) over {} storage levels{})", user + 1,
                             actions, kind.ideal ? "" : "or fewer ", std::int64_t{kind.bmax} + 1,
                             tables > 1 ? fmt::format(", {} own-generation values at most", tables) : ""),
                 "users", "reduce the demand range, bmax or cmax");
  std::vector<std::pair<double, std::int32_t>> built;  // (g, its table)
  for (std::size_t s = 0; s < tables; ++s) {
    const int t = static_cast<int>(s) / L_, l = static_cast<int>(s) % L_;
    const double g = p.own_generation(t, chain_.energy(t, l));
    const auto found = std::find_if(built.begin(), built.end(), [g](const auto& e) { return e.first == g; });
    if (found != built.end()) {
      kind.table.push_back(found->second);
      continue;
    }
    built.emplace_back(g, static_cast<std::int32_t>(action_tables_.size()));
    kind.table.push_back(built.back().second);
    action_tables_.push_back(build_table(kind, g, user, t, l));
    const std::vector<std::int32_t>& c = action_tables_.back().consumption;
    kind.max_consumption = std::max(kind.max_consumption, *std::max_element(c.begin(), c.end()));
  }
  if (kind.ideal)
    SMG_CHECK(static_cast<std::int64_t>(action_tables_.back().offset.back()) == actions, "{} actions counted, {} built",
              actions, action_tables_.back().offset.back());
  for (std::size_t s = 0; s < stage_games; ++s)
    kind.stage_offset.push_back(checked_sum(
        kind.stage_offset.back(),
        action_tables_[static_cast<std::size_t>(kind.table[kind.table.size() == 1 ? 0 : s])].offset.back()));
  if (kind.stage_offset.back() > static_cast<std::size_t>(kIndexLimit)) throw too_many_actions(kind, user);
}

StorageGame::ActionTable StorageGame::build_table(const Kind& u, double g, std::size_t user, int t, int l) const {
  const StoragePhysics& p = physics_[static_cast<std::size_t>(u.physics)];
  ActionTable a;
  // The step depends on j = d − c only: one per feasible j, then the actions (d, c) in order.
  const std::int32_t j_min = u.dmin - u.cmax, j_max = u.dmax;
  for (int b = 0; b <= u.bmax; ++b) {
    a.offset.push_back(a.demand.size());
    a.flow_offset.push_back(a.flow_next.size());
    std::vector<std::optional<StorageStep>> steps;
    std::int32_t low = j_max + 1, high = j_min - 1;
    for (std::int32_t j = j_min; j <= j_max; ++j) {
      steps.push_back(p.step(b, u.bmax, j, 0, g));
      if (steps.back()) low = std::min(low, j), high = std::max(high, j);
    }
    for (std::int32_t j = low; j <= high; ++j) {
      const std::optional<StorageStep>& step = steps[static_cast<std::size_t>(j - j_min)];
      SMG_CHECK(step, "the feasible net purchases at b = {} are not an interval ({} in {}..{})", b, j, low, high);
      a.flow_next.push_back(StoragePhysics::round(step->next, u.bmax));
      a.flow_cost.push_back(step->cost);
    }
    a.flow_low.push_back(low);
    for (std::int32_t d = u.dmin; d <= u.dmax; ++d)
      for (std::int32_t c = std::max(0, d - high); c <= std::min(u.cmax, d - low); ++c) {
        const std::size_t j = static_cast<std::size_t>(d - c - low);
        a.demand.push_back(d);
        a.consumption.push_back(c);
        a.next.push_back(a.flow_next[a.flow_offset.back() + j]);
        a.cost.push_back(a.flow_cost[a.flow_offset.back() + j]);
        a.step.push_back(*steps[static_cast<std::size_t>(d - c - j_min)]);
      }
    if (a.demand.size() == a.offset.back()) {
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
  a.offset.push_back(a.demand.size());
  a.flow_offset.push_back(a.flow_next.size());
  return a;
}

StorageGame StorageGame::window(std::size_t first, std::size_t last) const {
  SMG_CHECK(first <= last && last <= classes(), "window [{}, {}) of {} classes", first, last, classes());
  StorageGame w;
  w.T_ = T_, w.L_ = L_;
  w.chain_ = chain_;
  w.a_ = a_, w.b_ = b_;
  w.kinds_ = kinds_;
  w.action_tables_ = action_tables_;
  w.physics_ = physics_;
  w.tables_ = tables_;
  w.leader_ = leader_;
  w.class_offset_ = class_offset_ + first;
  w.whole_classes_ = whole_classes();
  w.whole_users_ = whole_users();
  w.window_ = true;
  const auto slice = [first, last](const auto& v) {
    return std::remove_cvref_t<decltype(v)>(v.begin() + static_cast<std::ptrdiff_t>(first),
                                            v.begin() + static_cast<std::ptrdiff_t>(last));
  };
  w.count_ = slice(count_);
  w.first_user_ = slice(first_user_);
  w.stream_key_ = slice(stream_key_);
  w.kind_ = slice(kind_);
  w.initial_ = slice(initial_);
  w.theta_ = slice(theta_);
  w.table_ = slice(table_);
  for (auto [from, to] : {std::pair{&state_base_, &w.state_base_}, std::pair{&probability_base_, &w.probability_base_},
                          std::pair{&level_base_, &w.level_base_}}) {
    to->reserve(last - first + 1);
    for (std::size_t i = first; i <= last; ++i) to->push_back((*from)[i] - (*from)[first]);
  }
  for (std::int64_t c : w.count_) w.users_ += static_cast<std::size_t>(c);
  return w;
}

std::vector<std::uint32_t> StorageGame::user_classes() const {
  SMG_CHECK(!is_window(), "user_classes of a window of {} of {} classes", classes(), whole_classes());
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

int find_action(const StorageGame& game, std::size_t i, int t, int l, int b, std::int32_t d, std::int32_t c) {
  for (int k = 0; k < game.action_count(i, t, l, b); ++k) {
    const StorageAction a = game.action(i, t, l, b, k);
    if (a.demand == d && a.consumption == c) return k;
  }
  return -1;
}

PurePolicy lifted_policy(const StorageGame& game, const Population& users, const DemandProfile& demands) {
  require_liftable(users, game.chain());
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
          const StorageAction a = lifted_action(demands(s, game.first_user(i)), deliverable_units(game.physics(i), b),
                                                whole_units(game.own_generation(i, t, l)));
          const int k = find_action(game, i, t, l, b, a.demand, a.consumption);
          SMG_CHECK(k >= 0, "lifted action ({}, {}) infeasible for class {} at b = {}", a.demand, a.consumption, i, b);
          pure.action[game.state_index(i, t, l, b)] = k;
        }
  return pure;
}

}  // namespace smg
