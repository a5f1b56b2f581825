#include "smg/storage_game/tracked_users.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "smg/storage_game/lattice_evaluation.hpp"
#include "smg/util/error.hpp"

namespace smg {
namespace {

/// The actions (d, c) of the states of class i that tracking may record, per checkpoint: per
/// stage, every storage level at one level (bounded by the level with the most actions).
double traced_actions(const StorageGame& game, std::size_t i) {
  double actions = 0;
  for (int t = 0; t < game.stages(); ++t) {
    int most = 0;
    for (int l = 0; l < game.levels(); ++l) {
      int at_l = 0;
      for (int b = 0; b < game.storage_levels(i); ++b) at_l += game.action_count(i, t, l, b);
      most = std::max(most, at_l);
    }
    actions += most;
  }
  return actions;
}

/// Class i has a battery it can use (StoragePhysics::can_store).
bool stores(const StorageGame& game, std::size_t i) {
  return game.physics(i).can_store(game.bmax(i), game.initial_storage(i));
}

}  // namespace

std::vector<std::size_t> storage_classes(const StorageGame& game, const Population& users) {
  SMG_CHECK_EQ(users.size(), game.users());
  // (dmin, dmax, cmax, utility, bmax, b¹, physics): the storage part is (0, 0, −1) without a usable battery.
  using Key = std::tuple<std::int32_t, std::int32_t, std::int32_t, std::int32_t, std::int32_t, std::int32_t, int>;
  std::map<Key, std::size_t> seen;
  std::vector<const StoragePhysics*> physics;  // distinct physics of the classes that can store
  std::vector<std::size_t> out(game.classes());
  for (std::size_t i = 0; i < game.classes(); ++i) {
    const std::size_t u = game.first_user(i);
    const StoragePhysics& p = game.physics(i);
    const bool battery = stores(game, i);
    int kind = -1;
    if (battery) {
      const auto same = std::find_if(physics.begin(), physics.end(), [&](const StoragePhysics* q) { return *q == p; });
      kind = static_cast<int>(same - physics.begin());
      if (same == physics.end()) physics.push_back(&p);
    }
    const Key key{game.dmin(i),
                  game.dmax(i),
                  game.cmax(i),
                  users.utility_index.empty() ? -1 : users.utility_index[u],
                  battery ? game.bmax(i) : 0,
                  battery ? game.initial_storage(i) : 0,
                  kind};
    out[i] = seen.emplace(key, seen.size()).first->second;
  }
  return out;
}

std::vector<TrackedState> tracked_states(const StorageGame& game, const std::vector<std::size_t>& classes) {
  const std::vector<double> reach = game.chain().reach_probabilities();
  const int L = game.levels();
  std::vector<int> likeliest(static_cast<std::size_t>(game.stages()), 0);
  for (int t = 0; t < game.stages(); ++t)
    for (int l = 1; l < L; ++l)
      if (reach[static_cast<std::size_t>(t * L + l)] > reach[static_cast<std::size_t>(t * L + likeliest[t])])
        likeliest[t] = l;
  std::vector<TrackedState> out;
  for (std::size_t i : classes) {
    SMG_CHECK_LT(i, game.classes());
    for (int t = 0; t < game.stages(); ++t)
      for (int b = 0; b < game.storage_levels(i); ++b) out.push_back({i, t, likeliest[t], b});
  }
  return out;
}

std::vector<std::size_t> candidate_classes(const StorageGame& game, const Population& users, std::size_t checkpoints,
                                           std::size_t budget) {
  const std::vector<std::size_t> cls = storage_classes(game, users);
  const std::size_t classes = cls.empty() ? 0 : *std::max_element(cls.begin(), cls.end()) + 1;
  std::vector<std::vector<std::size_t>> members(classes);
  std::vector<double> cost(classes, 0.0);  // numbers recorded per game class of the storage class
  for (std::size_t i = 0; i < game.classes(); ++i) {
    if (members[cls[i]].empty()) cost[cls[i]] = static_cast<double>(checkpoints) * traced_actions(game, i);
    members[cls[i]].push_back(i);
  }
  double all = 0;
  for (std::size_t c = 0; c < classes; ++c) all += cost[c] * static_cast<double>(members[c].size());
  if (all <= static_cast<double>(budget)) {
    std::vector<std::size_t> every(game.classes());
    for (std::size_t i = 0; i < game.classes(); ++i) every[i] = i;
    return every;
  }
  // Each storage class gets an equal share of the budget (at least one class), its classes
  // evenly spread.
  std::vector<std::size_t> out;
  for (std::size_t c = 0; c < classes; ++c) {
    const double share = static_cast<double>(budget) / static_cast<double>(classes);
    const std::size_t m = members[c].size();
    const auto take = std::clamp<std::size_t>(static_cast<std::size_t>(share / cost[c]), 1, m);
    for (std::size_t k = 0; k < take; ++k) out.push_back(members[c][take == 1 ? 0 : k * (m - 1) / (take - 1)]);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

double trace_change(const ActionTrace& trace) {
  double length = 0;
  for (std::size_t c = 1; c < trace.probabilities.size(); ++c) {
    double tv = 0;
    for (std::size_t a = 0; a < trace.actions.size(); ++a)
      tv += std::abs(trace.probabilities[c][a] - trace.probabilities[c - 1][a]);
    length += tv / 2;
  }
  return length;
}

namespace {

/// policy_changes of the traced classes [first, last), whose policy `probabilities` holds from
/// class `first` on (its entry 0 is probability_index(first, 0, 0, 0)).
std::vector<std::pair<std::size_t, double>> policy_changes_of(const StorageGame& game, const StorageLearning& result,
                                                              std::size_t first, std::size_t last,
                                                              const double* probabilities) {
  std::map<std::size_t, std::pair<double, double>> sums;  // class → (Σ weight·change, Σ weight)
  std::map<std::size_t, std::vector<double>> reach;       // class → Pr(t, l, b) under the final policy
  const int L = game.levels();
  const std::size_t from = first < game.classes() ? game.probability_index(first, 0, 0, 0) : 0;
  for (const ActionTrace& trace : result.traces) {
    const TrackedState& s = trace.state;
    if (s.class_index < first || s.class_index >= last) continue;
    auto it = reach.find(s.class_index);
    if (it == reach.end())
      it = reach
               .emplace(s.class_index,
                        storage_distribution(
                            game, probabilities + (game.probability_index(s.class_index, 0, 0, 0) - from), s.class_index))
               .first;
    const double w =
        it->second[static_cast<std::size_t>((s.t * L + s.level) * game.storage_levels(s.class_index) + s.b)];
    auto& [weighted, weight] = sums[s.class_index];
    weighted += w * trace_change(trace);
    weight += w;
  }
  std::vector<std::pair<std::size_t, double>> out;
  for (const auto& [i, sw] : sums) out.emplace_back(i, sw.second > 0 ? sw.first / sw.second : 0.0);
  return out;
}

}  // namespace

std::vector<std::pair<std::size_t, double>> policy_changes(const StorageGame& game, const StorageLearning& result) {
  return policy_changes_of(game, result, 0, game.classes(), result.policy.probability.data());
}

std::vector<std::pair<std::size_t, double>> shared_policy_changes(const ProcessGroup& group, const ClassShards& shards,
                                                                  const StorageGame& game,
                                                                  const StorageLearning& result) {
  const std::size_t first = shards.first(group.rank()), last = shards.last(group.rank());
  const std::vector<std::pair<std::size_t, double>> mine =
      policy_changes_of(game, result, first, last, result.policy.probability.data());
  // Every traced class, in class order, with its change from the process holding it.
  std::vector<std::size_t> traced;
  for (const ActionTrace& trace : result.traces) traced.push_back(trace.state.class_index);
  std::sort(traced.begin(), traced.end());
  traced.erase(std::unique(traced.begin(), traced.end()), traced.end());
  std::vector<double> change(traced.size(), 0.0);
  std::vector<ClassEntries> entries;
  for (std::size_t k = 0; k < traced.size(); ++k) entries.push_back({traced[k], k, 1});
  for (const auto& [i, value] : mine)
    change[static_cast<std::size_t>(std::lower_bound(traced.begin(), traced.end(), i) - traced.begin())] = value;
  share_entries(group, shards, entries, change);
  std::vector<std::pair<std::size_t, double>> out;
  for (std::size_t k = 0; k < traced.size(); ++k) out.emplace_back(traced[k], change[k]);
  return out;
}

std::vector<std::size_t> most_changed_classes(const StorageGame& game, const Population& users,
                                              const StorageLearning& result, std::size_t count) {
  return most_changed_classes(game, users, policy_changes(game, result), count);
}

std::vector<std::size_t> most_changed_classes(const StorageGame& game, const Population& users,
                                              std::vector<std::pair<std::size_t, double>> change, std::size_t count) {
  // The most changed first; ties to the lower class.
  std::stable_sort(change.begin(), change.end(), [](const auto& x, const auto& y) { return x.second > y.second; });
  const std::vector<std::size_t> cls = storage_classes(game, users);
  std::vector<std::size_t> out;
  std::vector<char> storage_class_seen(game.classes(), 0);
  for (const bool batteries : {true, false})
    for (const auto& [i, value] : change)
      if (out.size() < count && !storage_class_seen[cls[i]] && stores(game, i) == batteries) {
        storage_class_seen[cls[i]] = 1;
        out.push_back(i);
      }
  for (const auto& [i, value] : change)
    if (out.size() < count && std::find(out.begin(), out.end(), i) == out.end()) out.push_back(i);
  std::sort(out.begin(), out.end());
  return out;
}

void keep_traces(StorageLearning& result, const std::vector<std::size_t>& keep) {
  std::erase_if(result.traces, [&](const ActionTrace& trace) {
    return std::find(keep.begin(), keep.end(), trace.state.class_index) == keep.end();
  });
}

}  // namespace smg
