#pragma once
// Which classes of identical users FP + MDP records the action probabilities of
// (learn/action_probabilities.csv, the learning panels of smg learn and smg report): the
// classes of given users, or by default the classes whose policy changes the most, every
// storage class among them. Index i is a class of the StorageGame (storage_game.hpp).
//   storage class  classes with the same sets (dmin, dmax, cmax), the same kind of utility (linear,
//                  or the same table) and the same storage: (bmax, b¹, battery physics and own
//                  generation) if the battery is usable (StoragePhysics::can_store), else none, so
//                  that an unusable battery (bmax = 0, x̄ = 0, ȳ = 0) or own generation alone
//                  makes no storage class of its own
//   tracked states of a class: every stage t at the likeliest level of t (from p¹), every b
//   change         of a tracked state: the path length Σ_c TV(π_c, π_{c+1}) of its action
//                  distribution over the checkpoints (TV = ½·Σ_a |Δπ(a)|); of a class: the
//                  mean over its tracked states weighted by how often the final policy
//                  reaches them
// Tracking costs one number per action, tracked state and checkpoint; above a budget the
// candidates are, per storage class, classes evenly spread over it (in class order).

#include <cstddef>
#include <utility>
#include <vector>

#include "smg/model/population.hpp"
#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/fictitious_play.hpp"

namespace smg {

/// The storage class of every class of `game` (built from `users`), numbered 0, 1, … in order
/// of their first class.
std::vector<std::size_t> storage_classes(const StorageGame& game, const Population& users);

/// The tracked states of each of `classes` (0-based), in class order, then t, then b.
std::vector<TrackedState> tracked_states(const StorageGame& game, const std::vector<std::size_t>& classes);

/// The classes to track in a run with `checkpoints` checkpoints: every class if the numbers
/// recorded fit in `budget`, else per storage class an even spread (at least one class each).
std::vector<std::size_t> candidate_classes(const StorageGame& game, const Population& users, std::size_t checkpoints,
                                           std::size_t budget);

/// The change of one trace (see above).
double trace_change(const ActionTrace& trace);

/// (class, change) of every class with traces in `result`, in class order.
std::vector<std::pair<std::size_t, double>> policy_changes(const StorageGame& game, const StorageLearning& result);
/// Collective, for a sharded learning (each process holds its classes' policy, `result.traces`
/// every traced class): policy_changes, each class's from the process holding it, on every process.
std::vector<std::pair<std::size_t, double>> shared_policy_changes(const ProcessGroup& group, const ClassShards& shards,
                                                                  const StorageGame& game,
                                                                  const StorageLearning& result);

/// At most `count` of the traced classes: the most changed of each storage class first (those
/// with a usable battery before the others, each in order of its most changed class, up to
/// `count`), then the most changed of the rest (ties: the lower class); returned in class order.
std::vector<std::size_t> most_changed_classes(const StorageGame& game, const Population& users,
                                              const StorageLearning& result, std::size_t count);
/// The same from the traced classes' changes (policy_changes or shared_policy_changes).
std::vector<std::size_t> most_changed_classes(const StorageGame& game, const Population& users,
                                              std::vector<std::pair<std::size_t, double>> change, std::size_t count);

/// Removes the traces of classes not in `keep`.
void keep_traces(StorageLearning& result, const std::vector<std::size_t>& keep);

}  // namespace smg
