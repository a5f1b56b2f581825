#include "smg/storage_game/tracked_users.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include "smg/model/error.hpp"
#include "smg/storage_game/lattice_evaluation.hpp"

namespace smg {
namespace {

/// An upper bound on the actions (d, c) at one storage level: c ∈ [b + d − bmax, b + d].
std::size_t action_bound(const Population& users, std::size_t i) {
  return static_cast<std::size_t>(users.dmax[i] - users.dmin[i] + 1) * static_cast<std::size_t>(users.bmax[i] + 1);
}

}  // namespace

std::vector<std::size_t> storage_classes(const Population& users) {
  using Key = std::tuple<std::int32_t, std::int32_t, std::int32_t, std::int32_t, std::int32_t, std::int32_t>;
  std::map<Key, std::size_t> seen;
  std::vector<std::size_t> out(users.size());
  for (std::size_t i = 0; i < users.size(); ++i) {
    const Key key{users.dmin[i],
                  users.dmax[i],
                  users.bmax[i],
                  users.cmax[i],
                  users.initial_storage[i],
                  users.utility_index.empty() ? -1 : users.utility_index[i]};
    out[i] = seen.emplace(key, seen.size()).first->second;
  }
  return out;
}

std::vector<TrackedState> tracked_states(const StorageGame& game, const std::vector<std::size_t>& users) {
  const std::vector<double> reach = game.chain().reach_probabilities();
  const int L = game.levels();
  std::vector<int> likeliest(static_cast<std::size_t>(game.stages()), 0);
  for (int t = 0; t < game.stages(); ++t)
    for (int l = 1; l < L; ++l)
      if (reach[static_cast<std::size_t>(t * L + l)] > reach[static_cast<std::size_t>(t * L + likeliest[t])])
        likeliest[t] = l;
  std::vector<TrackedState> out;
  for (std::size_t i : users) {
    SMG_CHECK_LT(i, game.users());
    for (int t = 0; t < game.stages(); ++t)
      for (int b = 0; b < game.storage_levels(i); ++b) out.push_back({i, t, likeliest[t], b});
  }
  return out;
}

std::vector<std::size_t> candidate_users(const StorageGame& game, const Population& users, std::size_t checkpoints,
                                         std::size_t budget) {
  SMG_CHECK_EQ(users.size(), game.users());
  const std::vector<std::size_t> cls = storage_classes(users);
  const std::size_t classes = users.size() ? *std::max_element(cls.begin(), cls.end()) + 1 : 0;
  std::vector<std::vector<std::size_t>> members(classes);
  std::vector<double> cost(classes, 0.0);  // numbers recorded per user of the class
  for (std::size_t i = 0; i < users.size(); ++i) {
    if (members[cls[i]].empty())
      cost[cls[i]] = static_cast<double>(checkpoints) * game.stages() * (users.bmax[i] + 1) * action_bound(users, i);
    members[cls[i]].push_back(i);
  }
  double all = 0;
  for (std::size_t c = 0; c < classes; ++c) all += cost[c] * static_cast<double>(members[c].size());
  if (all <= static_cast<double>(budget)) {
    std::vector<std::size_t> every(users.size());
    for (std::size_t i = 0; i < users.size(); ++i) every[i] = i;
    return every;
  }
  // Each class gets an equal share of the budget (at least one user), its users evenly spread.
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

std::vector<std::pair<std::size_t, double>> policy_changes(const StorageGame& game,
                                                           const FictitiousPlayResult& result) {
  std::map<std::size_t, std::pair<double, double>> sums;  // user → (Σ weight·change, Σ weight)
  std::map<std::size_t, std::vector<double>> reach;       // user → Pr(t, l, b) under the final policy
  const int L = game.levels();
  for (const ActionTrace& trace : result.traces) {
    const TrackedState& s = trace.state;
    auto it = reach.find(s.user);
    if (it == reach.end()) it = reach.emplace(s.user, storage_distribution(game, result.policy, s.user)).first;
    const double w = it->second[static_cast<std::size_t>((s.t * L + s.level) * game.storage_levels(s.user) + s.b)];
    auto& [weighted, weight] = sums[s.user];
    weighted += w * trace_change(trace);
    weight += w;
  }
  std::vector<std::pair<std::size_t, double>> out;
  for (const auto& [user, sw] : sums) out.emplace_back(user, sw.second > 0 ? sw.first / sw.second : 0.0);
  return out;
}

std::vector<std::size_t> most_changed_users(const StorageGame& game, const Population& users,
                                            const FictitiousPlayResult& result, std::size_t count) {
  std::vector<std::pair<std::size_t, double>> change = policy_changes(game, result);
  // The most changed first; ties to the lower user.
  std::stable_sort(change.begin(), change.end(), [](const auto& x, const auto& y) { return x.second > y.second; });
  const std::vector<std::size_t> cls = storage_classes(users);
  std::vector<std::size_t> out;
  std::vector<char> class_seen(users.size(), 0);
  for (const auto& [user, value] : change)
    if (out.size() < count && !class_seen[cls[user]]) {
      class_seen[cls[user]] = 1;
      out.push_back(user);
    }
  for (const auto& [user, value] : change)
    if (out.size() < count && std::find(out.begin(), out.end(), user) == out.end()) out.push_back(user);
  std::sort(out.begin(), out.end());
  return out;
}

void keep_traces(FictitiousPlayResult& result, const std::vector<std::size_t>& keep) {
  std::erase_if(result.traces, [&](const ActionTrace& trace) {
    return std::find(keep.begin(), keep.end(), trace.state.user) == keep.end();
  });
}

}  // namespace smg
