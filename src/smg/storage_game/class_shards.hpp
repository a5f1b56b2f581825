#pragma once
// The classes of a storage game dealt to the processes of a run (util/process_group.hpp,
// docs/parallel.md): contiguous ranges in class order, balanced by their action
// probabilities (the state-action pairs, which an iteration's work follows). A process
// computes its classes' best responses, averages and demands; the totals over all classes
// come from the demand exchange (demand_exchange.hpp), and whole policies and beliefs from
// share_classes before anything reads every class (NashConv, evaluation); the outputs read a
// sharded policy block by block (policy_blocks.hpp).

#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "smg/storage_game/storage_game.hpp"
#include "smg/util/process_group.hpp"

namespace smg {

struct ClassShards {
  std::vector<std::size_t> bounds;  ///< parts + 1 entries: part r holds classes [bounds[r], bounds[r + 1])
  int parts() const { return static_cast<int>(bounds.size()) - 1; }
  std::size_t first(int r) const { return bounds[static_cast<std::size_t>(r)]; }
  std::size_t last(int r) const { return bounds[static_cast<std::size_t>(r) + 1]; }
};

/// `parts` contiguous ranges of classes, each with about 1/parts of the action probabilities
/// (a range may be empty when there are fewer classes than parts).
ClassShards shard_classes(const StorageGame& game, int parts);

/// The shards of the running process group (one part per process).
ClassShards process_shards(const StorageGame& game);

/// Collective: class-major data, class i's entries at [start(i), start(i + 1)) with
/// start(classes) = data.size(): every process's classes to every process, so that each
/// holds all of `data` as the process owning each class computed it.
void share_classes(const ProcessGroup& group, const ClassShards& shards,
                   const std::function<std::size_t(std::size_t)>& start, std::span<double> data);

/// A range [at, at + count) of class-major data that belongs to class `class_index`.
struct ClassEntries {
  std::size_t class_index = 0, at = 0, count = 0;
};

/// Collective: only the given ranges of `data` (e.g. the tracked states' probabilities), each
/// from the process holding its class to every process; the rest of `data` is left as it is.
void share_entries(const ProcessGroup& group, const ClassShards& shards, std::span<const ClassEntries> entries,
                   std::span<double> data);

/// The start policy of a run on `window` (a process's classes of `whole`, or `whole` itself):
/// uniform when `initial` is empty, else `initial`'s slice for the window's classes (`initial`
/// is a policy of `whole`).
Policy window_start_policy(const StorageGame& window, const StorageGame& whole, const Policy& initial);

/// share_classes for a policy's probabilities (StorageGame::probability_index) and for
/// per-class blocks of `per_class` numbers (beliefs: T·L per class).
void share_policy(const ProcessGroup& group, const ClassShards& shards, const StorageGame& game, Policy& policy);
void share_blocks(const ProcessGroup& group, const ClassShards& shards, std::size_t per_class,
                  std::span<double> data);

}  // namespace smg
