#pragma once
// Which users FP + MDP records the action probabilities of (learn/action_probabilities.csv,
// the learning panels of smg learn and smg report): given, or by default the users whose
// policy changes the most, every storage class among them.
//   storage class  users with the same sets and storage, (dmin, dmax, bmax, cmax, b¹), and the
//                  same utility (linear, or the same table)
//   tracked states of a user: every stage t at the likeliest level of t (from p¹), every b
//   change         of a tracked state: the path length Σ_c TV(π_c, π_{c+1}) of its action
//                  distribution over the checkpoints (TV = ½·Σ_a |Δπ(a)|); of a user: the mean
//                  over its tracked states weighted by how often the final policy reaches them
// Tracking costs one number per action, tracked state and checkpoint; above a budget the
// candidates are, per class, users evenly spread over the class (in user order).

#include <cstddef>
#include <utility>
#include <vector>

#include "smg/model/population.hpp"
#include "smg/storage_game/fictitious_play.hpp"

namespace smg {

/// The storage class of every user, classes numbered 0, 1, … in order of their first user.
std::vector<std::size_t> storage_classes(const Population& users);

/// The tracked states of each of `users` (0-based), in user order, then t, then b.
std::vector<TrackedState> tracked_states(const StorageGame& game, const std::vector<std::size_t>& users);

/// The users to track in a run with `checkpoints` checkpoints: every user if the numbers
/// recorded fit in `budget`, else per class an even spread (at least one user per class).
std::vector<std::size_t> candidate_users(const StorageGame& game, const Population& users, std::size_t checkpoints,
                                         std::size_t budget);

/// The change of one trace (see above).
double trace_change(const ActionTrace& trace);

/// (user, change) of every user with traces in `result`, in user order.
std::vector<std::pair<std::size_t, double>> policy_changes(const StorageGame& game, const FictitiousPlayResult& result);

/// At most `count` of the traced users: the most changed of each class first (classes in
/// order, up to `count`), then the most changed of the others (ties: the lower user);
/// returned in user order.
std::vector<std::size_t> most_changed_users(const StorageGame& game, const Population& users,
                                            const FictitiousPlayResult& result, std::size_t count);

/// Removes the traces of users not in `keep`.
void keep_traces(FictitiousPlayResult& result, const std::vector<std::size_t>& keep);

}  // namespace smg
