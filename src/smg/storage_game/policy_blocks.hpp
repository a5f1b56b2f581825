#pragma once
// A policy of every class read a block of classes at a time, in class order: what the writers
// of per-class files (policy.json, policy.csv, storage_profile.csv) read, so that they never need
// the whole policy in one process (docs/parallel.md, "What each process holds"). A run alone
// has one block, the whole policy. In a run whose processes each hold only their classes
// (StorageLearning::sharded, class_shards.hpp) rank 0 reads its own classes first, then every
// other process's, received in blocks of whole classes of at most `round` numbers (one class
// when a class has more): rank 0 then holds its own classes and one block, never the whole.

#include <cstddef>
#include <functional>
#include <span>

#include "smg/storage_game/class_shards.hpp"
#include "smg/storage_game/storage_game.hpp"
#include "smg/storage_game/storage_learning.hpp"
#include "smg/util/process_group.hpp"

namespace smg {

/// Classes [first, last) of a game and their action probabilities, laid out as the policy of
/// game.window(first, last): `probability[0]` is the whole policy's entry at
/// probability_index(first, 0, 0, 0).
struct PolicyBlock {
  std::size_t first = 0, last = 0;
  const Policy* policy = nullptr;  ///< the block's probabilities (at least the window's)
  /// The probabilities of the actions of class i (first ≤ i < last) at (t, l, b) of `game`, the
  /// whole game the block was cut from.
  const double* at(const StorageGame& game, std::size_t i, int t, int l, int b) const {
    return policy->probability.data() + (game.probability_index(i, t, l, b) - game.probability_index(first, 0, 0, 0));
  }
};

class PolicyBlocks {
 public:
  /// Blocks of at most 2^20 numbers (8 MB) by default.
  static constexpr std::size_t kRound = std::size_t{1} << 20;
  /// The whole policy of `game`, in one block, in this process alone.
  PolicyBlocks(const StorageGame& game, const Policy& whole);
  /// A sharded policy: this process of `group` holds `part`, the policy of its classes
  /// [shards.first(rank), shards.last(rank)) laid out as their window's (on rank 0 it may hold
  /// more classes after them: only its own are read from it).
  PolicyBlocks(const ProcessGroup& group, ClassShards shards, const StorageGame& game, const Policy& part,
               std::size_t round = kRound);

  /// Whether this process reads the blocks (rank 0, or the process alone); the others only send.
  bool reads() const { return group_ == nullptr || group_->root(); }
  /// Collective (every process calls it, the same number of times): on the reading process,
  /// `read` for every class's block in class order, every class once; on the others, their
  /// classes sent to rank 0 block by block (`read` is not called and may be empty).
  void each(const std::function<void(const PolicyBlock&)>& read) const;
  /// The most numbers of probabilities received in one block so far (0 alone): besides its own
  /// classes, what rank 0 held of the others' at once.
  std::size_t largest_block() const { return largest_; }

 private:
  const StorageGame& game_;
  const Policy& part_;
  const ProcessGroup* group_ = nullptr;  // null: alone
  ClassShards shards_;
  std::size_t round_ = kRound;
  mutable std::size_t largest_ = 0;
  mutable Policy received_;
};

/// The blocks of a learning's policy: the whole policy, or its sharded parts over processes()
/// (process_shards) when the learning is sharded.
PolicyBlocks policy_blocks(const StorageGame& game, const StorageLearning& learning);

}  // namespace smg
