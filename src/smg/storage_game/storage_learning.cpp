#include "smg/storage_game/storage_learning.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include <limits>
#include <span>

#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/demand_exchange.hpp"
#include "smg/util/error.hpp"

#include "smg/storage_game/nash_conv.hpp"

namespace smg {

std::string StorageLearning::brief_report() const {
  std::string nc = fmt::format("{} not computed", certificate);
  if (!cce_gap.empty()) {
    const CceGapPoint& p = cce_gap.back();
    const ReportedNashConv v = reported_nashconv(p.sum_over_users, p.mean_per_user);
    nc = fmt::format("CCE gap {:.6g} per user ({:.6g} summed over users, largest {:.6g}) at iteration {} ({})",
                     v.mean_per_user, v.sum_over_users, p.max_per_user, p.iteration, p.method);
  } else if (!nashconv.empty()) {
    const ReportedNashConv v = reported_nashconv(nashconv.back().sum_over_users, nashconv.back().mean_per_user);
    nc = fmt::format("NashConv {:.6g} per user ({:.6g} summed over users) at iteration {} ({})", v.mean_per_user,
                     v.sum_over_users, nashconv.back().iteration, nashconv.back().method);
  }
  return fmt::format("{} ({}): {} iterations, {}", solver, variant, iterations, nc);
}

std::vector<std::int64_t> learning_checkpoints(std::int64_t iterations, std::int64_t every) {
  std::vector<std::int64_t> out{0};
  if (every > 0) {
    // k + every may not fit: stop before it would pass `iterations`.
    for (std::int64_t k = every; k <= iterations; k += every) {
      out.push_back(k);
      if (k > iterations - every) break;
    }
  } else {
    for (std::int64_t scale = 1; scale <= iterations; scale *= 10) {
      for (std::int64_t m = 1; m <= 9 && m * scale <= iterations; ++m) out.push_back(m * scale);
      if (scale > iterations / 10) break;
    }
  }
  if (out.back() != iterations) out.push_back(iterations);
  return out;
}

std::int64_t learning_checkpoint_count(std::int64_t iterations, std::int64_t every) {
  if (iterations < 1) return 1;
  if (every > 0) {
    const std::int64_t multiples = iterations / every;  // k·every ≤ iterations, k ≥ 1
    if (multiples > std::numeric_limits<std::int64_t>::max() - 2) return std::numeric_limits<std::int64_t>::max();
    return 1 + multiples + (iterations % every != 0 ? 1 : 0);
  }
  std::int64_t count = 1, last = 0;  // iteration 0
  for (std::int64_t scale = 1; scale <= iterations; scale *= 10) {
    for (std::int64_t m = 1; m <= 9 && m * scale <= iterations; ++m) ++count, last = m * scale;
    if (scale > iterations / 10) break;
  }
  return count + (last != iterations ? 1 : 0);
}

std::int64_t resolved_checkpoint_every(const StorageGame& game, std::int64_t every) {
  constexpr std::uint64_t kEveryIterationNodeLimit = 10'000;
  if (every >= 0) return every;
  return game.tree_nodes(kEveryIterationNodeLimit + 1) <= kEveryIterationNodeLimit ? 1 : 0;
}

std::vector<TrackedState> default_tracked_states(const StorageGame& game) {
  const std::vector<double> reach = game.chain().reach_probabilities();
  std::vector<TrackedState> out;
  for (std::size_t i = 0; i < std::min<std::size_t>(game.classes(), 8); ++i)
    for (int t = 0; t < game.stages(); ++t) {
      int best = 0;
      for (int l = 1; l < game.levels(); ++l)
        if (reach[static_cast<std::size_t>(t * game.levels() + l)] >
            reach[static_cast<std::size_t>(t * game.levels() + best)])
          best = l;
      for (int b = 0; b < game.storage_levels(i); ++b) out.push_back({i, t, best, b});
    }
  return out;
}

void require_tracked_states(const StorageGame& game, const std::vector<TrackedState>& tracked) {
  for (const TrackedState& s : tracked)
    if (s.class_index >= game.classes() || s.t < 0 || s.t >= game.stages() || s.level < 0 || s.level >= game.levels() ||
        s.b < 0 || s.b >= game.storage_levels(s.class_index))
      throw Error("tracked", fmt::format("state (class {}, t {}, level {}, b {}) is not a state of the game",
                                         s.class_index + 1, s.t + 1, s.level + 1, s.b));
}

void require_start_shape(const StorageGame& game, const std::vector<TrackedState>& tracked,
                         const Policy& initial_policy) {
  require_tracked_states(game, tracked);
  if (!initial_policy.probability.empty() && initial_policy.probability.size() != game.probabilities())
    throw SettingsError("initial_policy", fmt::format("has {} probabilities, the game's policies have {}",
                                                      initial_policy.probability.size(), game.probabilities()));
}

void require_stopping_tolerance(const char* option, const std::optional<double>& tolerance, bool computed,
                                const char* certificate) {
  if (tolerance && !(*tolerance > 0 && std::isfinite(*tolerance)))
    throw SettingsError(option, fmt::format("value {} is not allowed, must be a finite number > 0", *tolerance));
  if (tolerance && !computed)
    throw SettingsError(option, fmt::format("needs {} at the checkpoints; do not combine it with `nashconv=none`",
                                            certificate));
}

void others_expected_demand(const StorageGame& game, std::size_t first, std::size_t last,
                            const std::vector<double>& own, const std::vector<double>& reach,
                            DemandExchange& exchange, std::vector<double>& contribution, std::vector<double>& totals,
                            std::vector<double>& beliefs) {
  const std::size_t S = totals.size();
  for (std::size_t i = first; i < last; ++i)
    for (std::size_t s = 0; s < S; ++s) contribution[i * S + s] = game.weight(i) * own[i * S + s];
  // A window's classes are the whole game's from class_offset() on.
  const ClassBlock mine{game.class_offset() + first, last - first,
                        std::span<const double>(contribution.data() + first * S, (last - first) * S)};
  exchange.total_demand(game.whole_classes(), std::span(&mine, 1), totals);
  for (std::size_t i = first; i < last; ++i)
    for (std::size_t s = 0; s < S; ++s)
      beliefs[i * S + s] = reach[s] > 0 ? (totals[s] - own[i * S + s]) / reach[s] : 0.0;
}

void start_learning(const StorageGame& game, std::int64_t iterations, std::int64_t every,
                    const std::vector<TrackedState>& tracked, StorageLearning& learning) {
  learning.iterations = iterations;
  learning.schedule =
      every == 1 ? "every iteration" : every > 1 ? fmt::format("every {} iterations", every) : "log-spaced";
  learning.checkpoints = learning_checkpoints(iterations, every);
  for (const TrackedState& s : tracked) {
    ActionTrace trace{s, {}, {}};
    for (int k = 0; k < game.action_count(s.class_index, s.t, s.level, s.b); ++k)
      trace.actions.push_back(game.action(s.class_index, s.t, s.level, s.b, k));
    learning.traces.push_back(std::move(trace));
  }
}

void share_checkpoint_policy(const StorageGame& game, const ClassShards& shards, bool nashconv,
                             StorageLearning& learning) {
  if (processes().size() == 1) return;
  if (nashconv) return share_policy(processes(), shards, game, learning.policy);
  std::vector<ClassEntries> traced;
  for (const ActionTrace& trace : learning.traces) {
    const TrackedState& s = trace.state;
    traced.push_back({s.class_index, game.probability_index(s.class_index, s.t, s.level, s.b),
                      static_cast<std::size_t>(game.action_count(s.class_index, s.t, s.level, s.b))});
  }
  share_entries(processes(), shards, traced, learning.policy.probability);
}

namespace {

/// NashConv of `r.policy` on `game` (a window when sharded) at checkpoint k, reported and timed.
bool record_nashconv(const StorageGame& game, std::int64_t k, const std::optional<NashConvOptions>& nashconv,
                     const std::optional<double>& tolerance, const StorageCallbacks& callbacks, StorageLearning& r);

}  // namespace

StorageGame process_window(const StorageGame& game, const ClassShards& shards) {
  const int rank = processes().rank();
  return game.window(shards.first(rank), shards.last(rank));
}

bool record_sharded_checkpoint(const ClassShards& shards, const StorageGame& window,
                               std::int64_t k, const std::optional<NashConvOptions>& nashconv,
                               const std::optional<double>& tolerance, const StorageCallbacks& callbacks,
                               StorageLearning& r) {
  // Every process gives a slice of all the traced numbers: its classes', 0 for the others'.
  const ProcessGroup& group = processes();
  const auto R = static_cast<std::size_t>(group.size()), rank = static_cast<std::size_t>(group.rank());
  const auto owner = [&](std::size_t i) {
    return static_cast<std::size_t>(std::upper_bound(shards.bounds.begin(), shards.bounds.end(), i) -
                                    shards.bounds.begin() - 1);
  };
  std::size_t total = 0;
  for (const ActionTrace& trace : r.traces) total += trace.actions.size();
  std::vector<double> slices(R * total, 0.0);
  std::size_t at = 0;
  for (const ActionTrace& trace : r.traces) {
    const TrackedState& s = trace.state;
    if (owner(s.class_index) == rank) {
      const double* pi = r.policy.probability.data() +
                         window.probability_index(s.class_index - window.class_offset(), s.t, s.level, s.b);
      std::copy_n(pi, trace.actions.size(), slices.begin() + static_cast<std::ptrdiff_t>(rank * total + at));
    }
    at += trace.actions.size();
  }
  group.all_gather(std::span<const double>(slices.data() + rank * total, total), std::vector<std::size_t>(R, total),
                   slices);
  at = 0;
  for (ActionTrace& trace : r.traces) {
    const double* pi = slices.data() + owner(trace.state.class_index) * total + at;
    trace.probabilities.emplace_back(pi, pi + trace.actions.size());
    at += trace.actions.size();
  }
  return record_nashconv(window, k, nashconv, tolerance, callbacks, r);
}

bool record_checkpoint(const StorageGame& game, std::int64_t k, const std::optional<NashConvOptions>& nashconv,
                       const std::optional<double>& tolerance, const StorageCallbacks& callbacks, StorageLearning& r) {
  for (ActionTrace& trace : r.traces) {
    const double* pi = r.policy.probability.data() +
                       game.probability_index(trace.state.class_index, trace.state.t, trace.state.level, trace.state.b);
    trace.probabilities.emplace_back(pi, pi + trace.actions.size());
  }
  return record_nashconv(game, k, nashconv, tolerance, callbacks, r);
}

namespace {

bool record_nashconv(const StorageGame& game, std::int64_t k, const std::optional<NashConvOptions>& nashconv,
                     const std::optional<double>& tolerance, const StorageCallbacks& callbacks, StorageLearning& r) {
  if (!nashconv) return false;
  const auto started = std::chrono::steady_clock::now();
  const NashConvResult nc = nash_conv(game, r.policy, *nashconv);
  r.nashconv.push_back({k, nc.sum_over_users, nc.mean_per_user, nc.method_name(), nc.certificate});
  r.nashconv_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (callbacks.checkpoint) callbacks.checkpoint(r.nashconv.back());
  r.converged = tolerance && nc.mean_per_user <= *tolerance;
  return r.converged;
}

}  // namespace

}  // namespace smg
